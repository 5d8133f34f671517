#include "common/ddpg/mlp.h"

#include <cmath>

#include "gtest/gtest.h"

namespace mndq {
namespace {

// L = Σ c ⊙ f(x): dL/df = c, so Backward(c) must give dL/dθ and dL/dx.
float Loss(const Mlp& net, const Eigen::MatrixXf& x, const Eigen::MatrixXf& c) {
  return (net.Forward(x, nullptr).array() * c.array()).sum();
}

// Central differences in float: step 1e-2, agreement within 2% of the larger magnitude
// (or 2e-3 absolutely for gradients near zero).
void ExpectNear(float analytic, float numeric, const std::string& what) {
  const float tolerance = std::max(2e-3f, 0.02f * std::max(std::abs(analytic), std::abs(numeric)));
  EXPECT_NEAR(analytic, numeric, tolerance) << what;
}

void CheckGradients(Mlp::Output output) {
  Rng rng(7, 0, Stream::kNetworkInit);
  Mlp net({4, 6, 5, 3}, output, 0.5f, rng);
  Eigen::MatrixXf x = Eigen::MatrixXf::Random(4, 3);
  const Eigen::MatrixXf c = Eigen::MatrixXf::Random(3, 3);
  Mlp::Cache cache;
  net.Forward(x, &cache);
  Mlp::Gradients g;
  const Eigen::MatrixXf dx = net.Backward(cache, c, &g);
  // dL/dv by central differences, v nudged in place and restored.
  auto numeric = [&](float& v) {
    const float h = 1e-2f, saved = v;
    v = saved + h;
    const float up = Loss(net, x, c);
    v = saved - h;
    const float down = Loss(net, x, c);
    v = saved;
    return (up - down) / (2 * h);
  };
  for (int l = 0; l < net.layers(); ++l) {
    for (int i = 0; i < net.weights()[l].size(); ++i) {
      ExpectNear(g.weights[l].data()[i], numeric(net.weights()[l].data()[i]),
                 "weight " + std::to_string(i) + " of layer " + std::to_string(l));
    }
    for (int i = 0; i < net.biases()[l].size(); ++i) {
      ExpectNear(g.biases[l][i], numeric(net.biases()[l][i]), "bias of layer " + std::to_string(l));
    }
  }
  for (int i = 0; i < x.size(); ++i) {
    ExpectNear(dx.data()[i], numeric(x.data()[i]), "input " + std::to_string(i));
  }
}

TEST(MlpTest, LinearOutputGradientsMatchFiniteDifferences) { CheckGradients(Mlp::Output::kLinear); }
TEST(MlpTest, TanhOutputGradientsMatchFiniteDifferences) { CheckGradients(Mlp::Output::kTanh); }

TEST(MlpTest, TanhOutputStaysInRange) {
  Rng rng(1, 0, Stream::kNetworkInit);
  Mlp net({2, 8, 2}, Mlp::Output::kTanh, 10.0f, rng);
  const Eigen::MatrixXf y = net.Forward(100 * Eigen::MatrixXf::Random(2, 50), nullptr);
  EXPECT_LE(y.maxCoeff(), 1.0f);
  EXPECT_GE(y.minCoeff(), -1.0f);
}

TEST(MlpTest, SoftUpdateMovesTauOfTheWay) {
  Rng rng(1, 0, Stream::kNetworkInit);
  Mlp a({2, 3, 1}, Mlp::Output::kLinear, 1.0f, rng);
  Mlp b({2, 3, 1}, Mlp::Output::kLinear, 1.0f, rng);
  const Eigen::MatrixXf a0 = a.weights()[0], b0 = b.weights()[0];
  a.SoftUpdateFrom(b, 0.25f);
  EXPECT_TRUE(a.weights()[0].isApprox(0.25f * b0 + 0.75f * a0));
  a.SoftUpdateFrom(b, 1.0f);
  EXPECT_TRUE(a.weights()[0].isApprox(b0));
}

TEST(MlpTest, AdamFitsALinearFunction) {
  Rng rng(3, 0, Stream::kNetworkInit);
  Mlp net({1, 16, 1}, Mlp::Output::kLinear, 0.1f, rng);
  Adam adam(net, 1e-2f);
  const Eigen::MatrixXf x = Eigen::RowVectorXf::LinSpaced(32, -1, 1);
  const Eigen::MatrixXf y = 3 * x.array() - 1;
  auto mse = [&] { return (net.Forward(x, nullptr) - y).squaredNorm() / 32; };
  const float before = mse();
  for (int i = 0; i < 500; ++i) {
    Mlp::Cache cache;
    const Eigen::MatrixXf out = net.Forward(x, &cache);
    Mlp::Gradients g;
    net.Backward(cache, (2.0f / 32) * (out - y), &g);
    adam.Step(g, net);
  }
  EXPECT_LT(mse(), 0.01f * before);
}

}  // namespace
}  // namespace mndq
