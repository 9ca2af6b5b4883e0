// SPDX-License-Identifier: MIT
#pragma once
// One dense layer y = f(W x + b), batched (one column per sample), as a view into the
// flat parameter and gradient vectors of its network. The layer owns no parameters; it
// owns the packing buffers of its three products (forward, ∂L/∂W and ∂L/∂x), allocated
// once for the network's largest batch.

#include <Eigen/Core>

#include "pggpm/nn/activation.hpp"
#include "pggpm/nn/gemm.hpp"

namespace pggpm::nn {

template <class Scalar>
class DenseLayer {
 public:
  using Index = Eigen::Index;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<Matrix>;
  using ConstMatrixMap = Eigen::Map<const Matrix>;
  using VectorMap = Eigen::Map<Vector>;
  using ConstVectorMap = Eigen::Map<const Vector>;

  /// Parameters of this layer start at `offset` in the flat vector: W (out×in, column
  /// major), then b (out).
  DenseLayer(Index in, Index out, Activation activation, Index offset, Index max_batch)
      : in_(in),
        out_(out),
        activation_(activation),
        offset_(offset),
        forward_gemm_(out, max_batch, in),
        weight_gradient_gemm_(out, in, max_batch),
        input_gradient_gemm_(in, max_batch, out),
        ones_(Vector::Ones(max_batch)) {}

  Index input_dim() const { return in_; }
  Index output_dim() const { return out_; }
  Activation activation() const { return activation_; }
  Index offset() const { return offset_; }
  Index parameter_count() const { return out_ * in_ + out_; }

  MatrixMap weight(Scalar* flat) const { return MatrixMap(flat + offset_, out_, in_); }
  ConstMatrixMap weight(const Scalar* flat) const { return ConstMatrixMap(flat + offset_, out_, in_); }
  VectorMap bias(Scalar* flat) const { return VectorMap(flat + offset_ + out_ * in_, out_); }
  ConstVectorMap bias(const Scalar* flat) const { return ConstVectorMap(flat + offset_ + out_ * in_, out_); }

  /// y (out×n) = f(W x + b) for x (in×n). Bias first, the product accumulated onto it,
  /// then the activation in place: three passes over y, no temporaries.
  void forward(const Scalar* params, const Scalar* x, Index n, Scalar* y) const {
    MatrixMap ym(y, out_, n);
    ym.colwise() = bias(params);
    forward_gemm_.run(false, false, out_, n, in_, params + offset_, out_, x, in_, y, out_, Scalar(1));
    apply_activation(activation_, ym);
  }

  /// Given g = ∂L/∂y (out×n), overwritten with ∂L/∂z = g ⊙ f'(z). Then, if `grads` is
  /// not null, ∂L/∂W += δ xᵀ and ∂L/∂b += δ 1; if `dx` is not null, dx (in×n) = Wᵀ δ.
  void backward(const Scalar* params, const Scalar* x, const Scalar* y, Index n, Scalar* g, Scalar* grads,
                Scalar* dx) const {
    MatrixMap gm(g, out_, n);
    multiply_by_derivative(activation_, gm, ConstMatrixMap(y, out_, n));
    if (grads) {
      weight_gradient_gemm_.run(false, true, out_, in_, n, g, out_, x, in_, grads + offset_, out_, Scalar(1));
      bias(grads).noalias() += gm * ones_.head(n);  // δ·1 as a matrix–vector product
    }
    if (dx) {
      MatrixMap(dx, in_, n).setZero();
      input_gradient_gemm_.run(true, false, in_, n, out_, params + offset_, out_, g, out_, dx, in_, Scalar(1));
    }
  }

 private:
  Index in_, out_;
  Activation activation_;
  Index offset_;
  detail::Gemm<Scalar> forward_gemm_, weight_gradient_gemm_, input_gradient_gemm_;
  Vector ones_;
};

}  // namespace pggpm::nn
