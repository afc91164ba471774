#include "ppos/core/mlp.hpp"

#include <Eigen/QR>
#include <stdexcept>

namespace ppos::core {

Activation parse_activation(const std::string& name) {
  if (name == "relu") return Activation::kRelu;
  if (name == "tanh") return Activation::kTanh;
  throw std::invalid_argument("unknown activation '" + name + "' (expected relu or tanh)");
}

std::string to_string(Activation activation) {
  return activation == Activation::kRelu ? "relu" : "tanh";
}

Mlp::Mlp(int input_size, std::vector<int> hidden_sizes, int output_size, Activation activation)
    : activation_(activation) {
  if (input_size <= 0 || output_size <= 0) {
    throw std::invalid_argument("Mlp: input and output sizes must be positive, got " +
                                std::to_string(input_size) + " and " + std::to_string(output_size));
  }
  sizes_.clear();
  sizes_.push_back(input_size);
  for (int h : hidden_sizes) {
    if (h <= 0)
      throw std::invalid_argument("Mlp: hidden size must be positive, got " + std::to_string(h));
    sizes_.push_back(h);
  }
  sizes_.push_back(output_size);
  int offset = 0;
  for (int l = 0; l < num_layers(); ++l) {
    offsets_.push_back(offset);
    offset += sizes_[l + 1] * sizes_[l] + sizes_[l + 1];
  }
  params_ = Vector::Zero(offset);
}

ConstMatrixMap Mlp::weight(int l) const {
  return ConstMatrixMap(params_.data() + offsets_[l], sizes_[l + 1], sizes_[l]);
}
ConstVectorMap Mlp::bias(int l) const {
  return ConstVectorMap(params_.data() + offsets_[l] + sizes_[l + 1] * sizes_[l], sizes_[l + 1]);
}
MatrixMap Mlp::weight_mut(int l) {
  return MatrixMap(params_.data() + offsets_[l], sizes_[l + 1], sizes_[l]);
}
VectorMap Mlp::bias_mut(int l) {
  return VectorMap(params_.data() + offsets_[l] + sizes_[l + 1] * sizes_[l], sizes_[l + 1]);
}

void Mlp::init_orthogonal(Rng& rng, const std::vector<double>& gains) {
  if (static_cast<int>(gains.size()) != num_layers()) {
    throw std::invalid_argument("Mlp::init_orthogonal: " + std::to_string(gains.size()) +
                                " gains for " + std::to_string(num_layers()) + " layers");
  }
  for (int l = 0; l < num_layers(); ++l) {
    const int rows = sizes_[l + 1];
    const int cols = sizes_[l];
    const int tall = std::max(rows, cols);
    const int wide = std::min(rows, cols);
    Matrix g(tall, wide);
    for (int j = 0; j < wide; ++j)
      for (int i = 0; i < tall; ++i) g(i, j) = rng.normal();
    Eigen::HouseholderQR<Matrix> qr(g);
    Matrix q = qr.householderQ() * Matrix::Identity(tall, wide);
    // Sign of R's diagonal makes the distribution uniform over orthogonal matrices.
    const Matrix r = qr.matrixQR().topRows(wide).triangularView<Eigen::Upper>();
    for (int j = 0; j < wide; ++j)
      if (r(j, j) < 0) q.col(j) *= -1.0;
    if (rows >= cols) {
      weight_mut(l) = gains[l] * q;
    } else {
      weight_mut(l) = gains[l] * q.transpose();
    }
    bias_mut(l).setZero();
  }
}

void Mlp::forward(const Matrix& x, Matrix& y, MlpCache& cache) const {
  if (x.rows() != input_size()) {
    throw std::invalid_argument("Mlp::forward: input has " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(input_size()));
  }
  const int last = num_layers() - 1;
  cache.hidden.resize(last);
  const Matrix* in = &x;
  for (int l = 0; l < last; ++l) {
    Matrix& h = cache.hidden[l];
    h.noalias() = weight(l) * (*in);
    h.colwise() += bias(l);
    if (activation_ == Activation::kRelu) {
      h = h.cwiseMax(0.0);
    } else {
      h = h.array().tanh();
    }
    in = &h;
  }
  y.noalias() = weight(last) * (*in);
  y.colwise() += bias(last);
}

void Mlp::backward(const Matrix& x, const MlpCache& cache, const Matrix& dy, Vector& grad,
                   Matrix* dx) const {
  grad.resize(params_.size());
  Matrix delta = dy;  // dLoss/d(pre-activation) of the current layer, [out_l x batch]
  Matrix d_in;
  for (int l = num_layers() - 1; l >= 0; --l) {
    const Matrix& in = (l == 0) ? x : cache.hidden[l - 1];
    MatrixMap gw(grad.data() + offsets_[l], sizes_[l + 1], sizes_[l]);
    VectorMap gb(grad.data() + offsets_[l] + sizes_[l + 1] * sizes_[l], sizes_[l + 1]);
    gw.noalias() = delta * in.transpose();
    gb = delta.rowwise().sum();
    if (l == 0 && dx == nullptr) break;
    d_in.noalias() = weight(l).transpose() * delta;
    if (l == 0) {
      *dx = d_in;
      break;
    }
    const Matrix& h = cache.hidden[l - 1];
    if (activation_ == Activation::kRelu) {
      delta = (h.array() > 0.0).select(d_in, 0.0);
    } else {
      delta = d_in.array() * (1.0 - h.array().square());
    }
  }
}

}  // namespace ppos::core
