// Layers: forward against naive reference loops (PyTorch's definitions), backward (weights and inputs)
// against central finite differences in double, and the adjoint identity <J v, w> = <v, J^T w> for
// each layer and for whole decoders.
#include <doctest/doctest.h>

#include <cmath>

#include "maif/nets/layers.hpp"
#include "maif/nets/network.hpp"
#include "maif/nets/random.hpp"

#include "central_difference.hpp"

using namespace maif::nets;
using Md = Matrix<double>;

namespace {

Md random_matrix(Eigen::Index r, Eigen::Index c, std::uint64_t seed) {
  Rng rng(seed);
  Md m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = 2.0 * rng.uniform() - 1.0;
  return m;
}

LayerParameters<double> random_parameters(const LayerDesc& l, std::uint64_t seed) {
  LayerParameters<double> p = zero_parameters<double>(l);
  p.weight = random_matrix(p.weight.rows(), p.weight.cols(), seed);
  if (p.bias.size()) p.bias = random_matrix(p.bias.size(), 1, seed + 1) * 0.1;
  return p;
}

double dot(const Md& a, const Md& b) { return (a.array() * b.array()).sum(); }

double activate(Activation a, double x) {
  switch (a) {
    case Activation::identity: return x;
    case Activation::relu: return x > 0 ? x : 0;
    case Activation::sigmoid: return 1 / (1 + std::exp(-x));
    case Activation::tanh_relu: return x > 0 ? std::tanh(x) : 0;
  }
  return 0;
}

// Naive forward of one sample by the textbook definitions (PyTorch layouts).
std::vector<double> reference_forward(const LayerDesc& l, const LayerParameters<double>& p, const double* x) {
  std::vector<double> y(l.out.size(), 0.0);
  const int k = l.kernel, s = l.stride, pad = l.padding;
  const double* W = p.weight.data();
  switch (l.kind) {
    case LayerKind::fully_connected:
      for (std::size_t o = 0; o < l.out.size(); ++o) {
        y[o] = p.bias[static_cast<Eigen::Index>(o)];
        for (std::size_t i = 0; i < l.in.size(); ++i) y[o] += W[o * l.in.size() + i] * x[i];
      }
      break;
    case LayerKind::conv2d:  // W[o][c][ky][kx]
      for (int o = 0; o < l.out.c; ++o)
        for (int oy = 0; oy < l.out.h; ++oy)
          for (int ox = 0; ox < l.out.w; ++ox) {
            double acc = p.bias[o];
            for (int c = 0; c < l.in.c; ++c)
              for (int ky = 0; ky < k; ++ky)
                for (int kx = 0; kx < k; ++kx) {
                  const int iy = oy * s - pad + ky, ix = ox * s - pad + kx;
                  if (iy < 0 || ix < 0 || iy >= l.in.h || ix >= l.in.w) continue;
                  acc += W[((o * l.in.c + c) * k + ky) * k + kx] * x[(c * l.in.h + iy) * l.in.w + ix];
                }
            y[(o * l.out.h + oy) * l.out.w + ox] = acc;
          }
      break;
    case LayerKind::conv_transpose2d:  // W[c][o][ky][kx]; each input pixel scatters its kernel
      for (int o = 0; o < l.out.c; ++o)
        for (int i = 0; i < l.out.h * l.out.w; ++i) y[o * l.out.h * l.out.w + i] = p.bias[o];
      for (int c = 0; c < l.in.c; ++c)
        for (int iy = 0; iy < l.in.h; ++iy)
          for (int ix = 0; ix < l.in.w; ++ix)
            for (int o = 0; o < l.out.c; ++o)
              for (int ky = 0; ky < k; ++ky)
                for (int kx = 0; kx < k; ++kx) {
                  const int oy = iy * s - pad + ky, ox = ix * s - pad + kx;
                  if (oy < 0 || ox < 0 || oy >= l.out.h || ox >= l.out.w) continue;
                  y[(o * l.out.h + oy) * l.out.w + ox] +=
                      W[((c * l.out.c + o) * k + ky) * k + kx] * x[(c * l.in.h + iy) * l.in.w + ix];
                }
      break;
    case LayerKind::max_pool2:
    case LayerKind::avg_pool2:
      for (int c = 0; c < l.out.c; ++c)
        for (int oy = 0; oy < l.out.h; ++oy)
          for (int ox = 0; ox < l.out.w; ++ox) {
            double v[4];
            for (int d = 0; d < 4; ++d) v[d] = x[(c * l.in.h + 2 * oy + d / 2) * l.in.w + 2 * ox + d % 2];
            y[(c * l.out.h + oy) * l.out.w + ox] = l.kind == LayerKind::max_pool2
                                                        ? std::max(std::max(v[0], v[1]), std::max(v[2], v[3]))
                                                        : (v[0] + v[1] + v[2] + v[3]) / 4;
          }
      break;
  }
  for (double& v : y) v = activate(l.activation, v);
  return y;
}

std::vector<LayerDesc> test_layers() {
  using A = Activation;
  return {
      fc({5, 1, 1}, {4, 1, 1}, A::relu),
      fc({2, 2, 2}, {3, 2, 1}, A::sigmoid),
      conv({2, 6, 5}, 3, 3, 1, 1, A::relu),
      conv({2, 8, 8}, 3, 4, 2, 1, A::identity),
      conv({3, 4, 4}, 2, 2, 1, 1, A::tanh_relu),  // the paper's 2x2 padding-1 (grows by one)
      conv({4, 3, 3}, 1, 1, 1, 0, A::relu),
      conv_t({3, 4, 3}, 2, 4, 2, 1, A::relu),
      conv_t({2, 3, 3}, 3, 1, 1, 0, A::identity),
      conv_t({2, 3, 4}, 1, 3, 2, 0, A::sigmoid),
      conv_t({2, 4, 4}, 1, 4, 2, 1, A::tanh_relu),
      max_pool({3, 5, 4}),
      avg_pool({2, 4, 5}),
  };
}

}  // namespace

TEST_CASE("forward matches naive reference loops for every layer kind") {
  int index = 0;
  for (const LayerDesc& l : test_layers()) {
    CAPTURE(index);
    REQUIRE(layer_is_consistent(l));
    const auto p = random_parameters(l, 100 + index);
    const Md x = random_matrix(static_cast<Eigen::Index>(l.in.size()), 3, 200 + index);
    Md y;
    layer_forward(l, p, x, y);
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      const auto ref = reference_forward(l, p, x.col(j).data());
      for (std::size_t i = 0; i < ref.size(); ++i) CHECK(y(static_cast<Eigen::Index>(i), j) == doctest::Approx(ref[i]).epsilon(1e-12));
    }
    ++index;
  }
}

TEST_CASE("backward: weight, bias and input gradients equal central finite differences (double)") {
  int index = 0;
  for (const LayerDesc& l : test_layers()) {
    CAPTURE(index);
    auto p = random_parameters(l, 300 + index);
    Md x = random_matrix(static_cast<Eigen::Index>(l.in.size()), 2, 400 + index);
    const Md w = random_matrix(static_cast<Eigen::Index>(l.out.size()), 2, 500 + index);
    Md y, dx;
    layer_forward(l, p, x, y);
    LayerParameters<double> g = zero_parameters<double>(l);
    layer_backward(l, p, x, y, w, l.has_parameters() ? &g : nullptr, &dx);
    auto loss = [&] {
      Md out;
      layer_forward(l, p, x, out);
      return dot(out, w);
    };
    auto fd = [&](double& v) { return maif::test::central_difference(v, loss); };
    double worst = 0;
    for (Eigen::Index i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(fd(x.data()[i]) - dx.data()[i]));
    for (Eigen::Index i = 0; i < p.weight.size(); ++i)
      worst = std::max(worst, std::abs(fd(p.weight.data()[i]) - g.weight.data()[i]));
    for (Eigen::Index i = 0; i < p.bias.size(); ++i)
      worst = std::max(worst, std::abs(fd(p.bias.data()[i]) - g.bias.data()[i]));
    CHECK(worst < 1e-7);
    ++index;
  }
}

TEST_CASE("adjoint test <J v, w> = <v, J^T w> for every layer") {
  int index = 0;
  for (const LayerDesc& l : test_layers()) {
    CAPTURE(index);
    const auto p = random_parameters(l, 600 + index);
    const Md x = random_matrix(static_cast<Eigen::Index>(l.in.size()), 1, 700 + index);
    const Md v = random_matrix(x.rows(), 1, 800 + index);
    const Md w = random_matrix(static_cast<Eigen::Index>(l.out.size()), 1, 900 + index);
    const double h = 1e-6;
    Md y, yp, ym, jtw;
    layer_forward(l, p, x, y);
    layer_forward(l, p, Md(x + h * v), yp);
    layer_forward(l, p, Md(x - h * v), ym);
    const Md jv = (yp - ym) / (2 * h);
    layer_backward(l, p, x, y, w, nullptr, &jtw);
    const double lhs = dot(jv, w), rhs = dot(v, jtw);
    CHECK(std::abs(lhs - rhs) <= 1e-7 * (1 + std::abs(lhs)));
    ++index;
  }
}

TEST_CASE("adjoint test of the whole mvae128 and paper decoders (the MAIF step's VJPs)") {
  for (const Architecture& a : {mvae128(), paper()}) {
    CAPTURE(a.name);
    for (const NetworkDesc* desc : {&a.visual_decoder, &a.proprio_decoder}) {
      Network<double> net = make_zero_network<double>(*desc);
      initialise(net, 42);
      for (auto& layer : net.layers)
        if (layer.bias.size()) layer.bias = random_matrix(layer.bias.size(), 1, 43) * 0.1;
      const Md z = random_matrix(static_cast<Eigen::Index>(a.latent_size()), 1, 44);
      const Md v = random_matrix(z.rows(), 1, 45);
      const Md w = random_matrix(static_cast<Eigen::Index>(desc->output().size()), 1, 46);
      NetworkTape<double> tape, tp, tm;
      const double h = 1e-6;
      forward(net, z, tape);
      forward(net, Md(z + h * v), tp);
      forward(net, Md(z - h * v), tm);
      Md jtw;
      backward(net, tape, w, nullptr, &jtw);
      const double lhs = dot((tp.output() - tm.output()) / (2 * h), w), rhs = dot(v, jtw);
      CAPTURE(lhs);
      CAPTURE(rhs);
      CHECK(std::abs(lhs - rhs) <= 1e-6 * (1 + std::abs(lhs)));
      CHECK(std::abs(rhs) > 1e-3);  // the test is not vacuous: the VJP is not zero
    }
  }
}

TEST_CASE("float and double layers agree") {
  const LayerDesc l = conv_t({8, 8, 8}, 4, 4, 2, 1, Activation::relu);
  const auto pd = random_parameters(l, 7);
  const Md xd = random_matrix(static_cast<Eigen::Index>(l.in.size()), 2, 8);
  LayerParameters<float> pf{pd.weight.cast<float>(), pd.bias.cast<float>()};
  Md yd;
  Matrix<float> yf;
  layer_forward(l, pd, xd, yd);
  layer_forward(l, pf, Matrix<float>(xd.cast<float>()), yf);
  CHECK((yf.cast<double>() - yd).cwiseAbs().maxCoeff() < 1e-5 * (1 + yd.cwiseAbs().maxCoeff()));
}
