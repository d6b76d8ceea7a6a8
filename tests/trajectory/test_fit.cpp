#include <gtest/gtest.h>

#include <rlc/trajectory/trajectory.hpp>

#include <cmath>
#include <random>

namespace {

using Vec = Eigen::VectorXd;

TEST(FourierFit, RecoversKnownCoefficientsFromNoiselessSamples) {
  const auto truth = rlc::presets::paper_knee_deg<double>();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  const int n = 400;
  Vec t(n), y(n);
  for (int i = 0; i < n; ++i) {
    t[i] = 0.02 * i + 0.01 * jitter(rng);  // irregular sampling over ~2.7 periods
    y[i] = truth.value(2.094 * t[i]);
  }
  const auto fit = rlc::fit_fourier_series<8>(Eigen::Ref<const Vec>(t), Eigen::Ref<const Vec>(y), 2.094);
  EXPECT_LT((fit.series.packed() - truth.packed()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(fit.rms_residual, 1e-9);
}

TEST(FourierFit, NoiseDegradesCoefficientsGracefully) {
  // With n samples spread evenly over whole periods and white noise σ, each
  // cos/sin coefficient has standard error σ·sqrt(2/n) (a0: σ/sqrt(n)).
  const auto truth = rlc::presets::paper_hip_deg<double>();
  const double period = 2 * 3.14159265358979323846 / 2.094;
  const int n = 3000;
  for (double sigma : {0.01, 0.1, 1.0}) {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, sigma);
    Vec t(n), y(n);
    for (int i = 0; i < n; ++i) {
      t[i] = 5 * period * i / n;
      y[i] = truth.value(2.094 * t[i]) + noise(rng);
    }
    const auto fit = rlc::fit_fourier_series<8>(Eigen::Ref<const Vec>(t), Eigen::Ref<const Vec>(y), 2.094);
    const double se = sigma * std::sqrt(2.0 / n);
    EXPECT_LT((fit.series.packed() - truth.packed()).cwiseAbs().maxCoeff(), 5 * se) << sigma;
    EXPECT_NEAR(fit.rms_residual, sigma, 0.1 * sigma) << sigma;
  }
}

TEST(FourierFit, UndeterminedSamplesThrowWithReason) {
  Vec t = Vec::LinSpaced(10, 0.0, 1.0), y = Vec::Zero(10);
  try {
    rlc::fit_fourier_series<8>(Eigen::Ref<const Vec>(t), Eigen::Ref<const Vec>(y), 2.0);
    FAIL() << "10 samples accepted for 17 coefficients";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 17 samples"), std::string::npos) << e.what();
  }
  // 100 samples but only 4 distinct phases: a quarter period apart.
  const double period = 2 * 3.14159265358979323846 / 2.0;
  Vec t4(100), y4 = Vec::Ones(100);
  for (int i = 0; i < 100; ++i) t4[i] = period / 4 * i;
  try {
    rlc::fit_fourier_series<8>(Eigen::Ref<const Vec>(t4), Eigen::Ref<const Vec>(y4), 2.0);
    FAIL() << "4 distinct phases accepted";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("distinct phases"), std::string::npos) << e.what();
  }
  Vec bad = Vec::LinSpaced(40, 0.0, 10.0), ybad = Vec::Zero(40);
  ybad[3] = std::nan("");
  EXPECT_THROW(rlc::fit_fourier_series<2>(Eigen::Ref<const Vec>(bad), Eigen::Ref<const Vec>(ybad), 2.0),
               rlc::ConfigError);
  Vec shorter = Vec::Zero(39);
  EXPECT_THROW(rlc::fit_fourier_series<2>(Eigen::Ref<const Vec>(bad), Eigen::Ref<const Vec>(shorter), 2.0),
               rlc::ConfigError);
}

TEST(FourierFit, FloatFitIsAccurateToSinglePrecision) {
  const auto truth = rlc::presets::paper_hip_deg<float>();
  Eigen::VectorXf t(200), y(200);
  for (int i = 0; i < 200; ++i) {
    t[i] = 0.015f * static_cast<float>(i);
    y[i] = truth.value(2.094f * t[i]);
  }
  const auto fit = rlc::fit_fourier_series<8>(Eigen::Ref<const Eigen::VectorXf>(t),
                                              Eigen::Ref<const Eigen::VectorXf>(y), 2.094f);
  EXPECT_LT((fit.series.packed() - truth.packed()).cwiseAbs().maxCoeff(), 2e-3f);
}

}  // namespace
