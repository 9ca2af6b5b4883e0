# SPDX-License-Identifier: MIT
pggpm_add_app(fit_pendulum_model main.cpp)
