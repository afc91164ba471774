#include "ppos/core/mlp.hpp"

#include <Eigen/QR>
#include <stdexcept>

#include "ppos/core/small_gemm.hpp"
#include "ppos/core/vector_math.hpp"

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
  const std::int64_t count = parameter_count(input_size, hidden_sizes, output_size);
  if (count > kMaxParams) {
    throw std::invalid_argument("Mlp: " + std::to_string(count) + " parameters, more than the " +
                                std::to_string(kMaxParams) + " a network may have");
  }
  int offset = 0;
  for (int l = 0; l < num_layers(); ++l) {
    offsets_.push_back(offset);
    offset += sizes_[l + 1] * sizes_[l] + sizes_[l + 1];
  }
  params_ = Vector::Zero(offset);
}

std::int64_t Mlp::parameter_count(int input_size, const std::vector<int>& hidden_sizes,
                                  int output_size) {
  std::int64_t count = 0;
  std::int64_t in = input_size;
  for (int h : hidden_sizes) {
    count += (in + 1) * h;
    in = h;
  }
  return count + (in + 1) * output_size;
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

void Mlp::forward(const ConstMatrixRef& x, Matrix& y, MlpCache& cache) const {
  y.resize(output_size(), x.cols());
  forward_into(x, y, cache);
}

void Mlp::forward_into(const ConstMatrixRef& x, Eigen::Ref<Matrix> y, MlpCache& cache) const {
  if (x.rows() != input_size()) {
    throw std::invalid_argument("Mlp::forward: input has " + std::to_string(x.rows()) +
                                " rows, expected " + std::to_string(input_size()));
  }
  if (y.rows() != output_size() || y.cols() != x.cols()) {
    throw std::invalid_argument("Mlp::forward: output block is " + std::to_string(y.rows()) + "x" +
                                std::to_string(y.cols()) + ", expected " +
                                std::to_string(output_size()) + "x" + std::to_string(x.cols()));
  }
  const int batch = static_cast<int>(x.cols());
  const int last = num_layers() - 1;
  cache.hidden.resize(last);
  const double* in = x.data();
  std::ptrdiff_t in_rs = x.innerStride(), in_cs = x.outerStride();
  for (int l = 0; l <= last; ++l) {
    const int rows = sizes_[l + 1];
    double* out = nullptr;
    std::ptrdiff_t ld = rows;
    if (l < last) {
      cache.hidden[l].resize(rows, batch);
      out = cache.hidden[l].data();
    } else {
      out = y.data();
      ld = y.outerStride();
    }
    small_gemm(rows, batch, sizes_[l], weight(l).data(), rows, in, in_rs, in_cs, out, ld,
               bias(l).data());
    if (l < last) {
      Matrix& h = cache.hidden[l];
      if (activation_ == Activation::kRelu) {
        h = h.cwiseMax(0.0);
      } else {
        tanh_inplace(h.data(), h.size());
      }
      in = h.data();
      in_rs = 1;
      in_cs = rows;
    }
  }
}

void Mlp::backward(const ConstMatrixRef& x, MlpCache& cache, const ConstMatrixRef& dy, Vector& grad,
                   Matrix* dx) const {
  grad.resize(params_.size());
  const int batch = static_cast<int>(x.cols());
  Matrix& delta = cache.delta;  // dLoss/d(pre-activation) of the current layer, [out_l x batch]
  Matrix& d_in = cache.d_in;
  delta = dy;
  for (int l = num_layers() - 1; l >= 0; --l) {
    const int out = sizes_[l + 1];
    const int in = sizes_[l];
    // gW = delta * input^T: B(p, j) = input(j, p), p over the batch.
    const double* input = l == 0 ? x.data() : cache.hidden[l - 1].data();
    const std::ptrdiff_t input_rs = l == 0 ? x.innerStride() : 1;
    const std::ptrdiff_t input_cs = l == 0 ? x.outerStride() : in;
    small_gemm(out, in, batch, delta.data(), out, input, input_cs, input_rs,
               grad.data() + offsets_[l], out);
    VectorMap(grad.data() + offsets_[l] + out * in, out) = delta.rowwise().sum();
    if (l == 0 && dx == nullptr) break;
    // d_in = W^T * delta, through a contiguous copy of W^T.
    cache.weight_t = weight(l).transpose();
    d_in.resize(in, batch);
    small_gemm(in, batch, out, cache.weight_t.data(), in, delta.data(), 1, out, d_in.data(), in);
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
