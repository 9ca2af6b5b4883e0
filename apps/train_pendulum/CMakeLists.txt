pggpm_add_app(train_pendulum main.cpp)
