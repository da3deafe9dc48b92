#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>
#include <unsupported/Eigen/MatrixFunctions>

#include "engine/continuous_system.hpp"
#include "models/motion/quadrotor.hpp"

using models::motion::NearHoverQuadrotor;
using models::motion::QuadrotorCommand;
using models::motion::QuadrotorParams;
using models::motion::Vec2;

namespace {

// The augmented linear system z = (x, y, vx, vy, pitch, roll, pitch_cmd, roll_cmd), z' = M z,
// built from the model equations independently of the implementation's closed form.
Eigen::Matrix<double, 8, 8> augmented_matrix(const QuadrotorParams& p) {
  Eigen::Matrix<double, 8, 8> m = Eigen::Matrix<double, 8, 8>::Zero();
  const double inv_tau = 1.0 / p.attitude_time_constant;
  m(0, 2) = 1.0;
  m(1, 3) = 1.0;
  m(2, 4) = p.gravity;
  m(3, 5) = -p.gravity;
  m(4, 4) = -inv_tau;
  m(4, 6) = inv_tau;
  m(5, 5) = -inv_tau;
  m(5, 7) = inv_tau;
  return m;
}

}  // namespace

TEST_CASE("quadrotor: the exact flow equals the augmented system's matrix exponential", "[quadrotor]") {
  const QuadrotorParams params;
  NearHoverQuadrotor quad(params);
  const QuadrotorCommand cmd{0.2, -0.15};
  quad.set_command(cmd);
  const std::vector<double> x0{1.0, -2.0, 0.5, -1.5, -0.1, 0.3};
  const Eigen::Matrix<double, 8, 8> m = augmented_matrix(params);
  for (double dt : {1e-6, 0.01, 0.1, 0.37, 1.0, 5.0}) {
    Eigen::Matrix<double, 8, 1> z;
    z << x0[0], x0[1], x0[2], x0[3], x0[4], x0[5], cmd.pitch, cmd.roll;
    const Eigen::Matrix<double, 8, 8> phi = (m * dt).exp();
    const Eigen::Matrix<double, 8, 1> expected = phi * z;
    std::vector<double> x(6);
    quad.flow(x0, dt, x);
    INFO("dt = " << dt);
    for (int i = 0; i < 6; ++i) CHECK(x[static_cast<std::size_t>(i)] == Approx(expected(i)).margin(1e-10 * (1.0 + dt * dt)).epsilon(0));
  }
}

TEST_CASE("quadrotor: exact flow agrees with Odeint to 1e-7 and composes", "[quadrotor]") {
  const QuadrotorParams params;
  NearHoverQuadrotor quad(params);
  quad.set_command({-0.3, 0.25});
  engine::IntegrationOptions numeric;
  numeric.force_numeric = true;
  numeric.abs_tolerance = 1e-12;
  numeric.rel_tolerance = 1e-12;
  std::vector<double> exact{0.0, 0.0, 2.0, -1.0, 0.1, -0.05}, odeint = exact;
  engine::integrate(quad, exact, 0.0, 2.0);
  engine::integrate(quad, odeint, 0.0, 2.0, {}, numeric);
  for (int i = 0; i < 6; ++i) CHECK(exact[static_cast<std::size_t>(i)] == Approx(odeint[static_cast<std::size_t>(i)]).margin(1e-7).epsilon(0));
  // flow(a + b) == flow(b) o flow(a)
  std::vector<double> x0{1.0, 2.0, 0.3, 0.4, 0.02, -0.01}, once(6), half(6), twice(6);
  quad.flow(x0, 0.7, once);
  quad.flow(x0, 0.3, half);
  quad.flow(half, 0.4, twice);
  for (int i = 0; i < 6; ++i) CHECK(once[static_cast<std::size_t>(i)] == Approx(twice[static_cast<std::size_t>(i)]).margin(1e-12).epsilon(0));
}

TEST_CASE("quadrotor: sign conventions, x'' = g pitch and y'' = -g roll", "[quadrotor]") {
  NearHoverQuadrotor quad(QuadrotorParams{});
  std::vector<double> x0{0, 0, 0, 0, 0.1, 0.1}, d(6);
  quad.derivative(x0, d);
  CHECK(d[2] == Approx(9.81 * 0.1));
  CHECK(d[3] == Approx(-9.81 * 0.1));
  CHECK(d[4] == Approx(-1.0));  // (0 - 0.1) / 0.1
}

TEST_CASE("quadrotor: flies 15 m to a waypoint within top speed, settles and barely overshoots", "[quadrotor]") {
  const QuadrotorParams params;
  NearHoverQuadrotor quad(params);
  const double control_period = 0.1;
  for (double angle : {0.0, std::numbers::pi / 6.0, -2.0}) {
    const Vec2 start(1.0, 2.0);
    const Vec2 dir(std::cos(angle), std::sin(angle));
    const Vec2 waypoint = start + 15.0 * dir;
    std::vector<double> x{start.x(), start.y(), 0.0, 0.0, 0.0, 0.0};
    double max_speed = 0.0, max_progress = 0.0, max_tilt = 0.0;
    double settled_at = -1.0;
    for (int k = 0; k < 150; ++k) {  // 15 s
      const QuadrotorCommand c = models::motion::waypoint_control(x, waypoint, params);
      max_tilt = std::max(max_tilt, std::hypot(c.pitch, c.roll));
      quad.set_command(c);
      // Check speed and position ten times per control period, not only at control events.
      for (int s = 0; s < 10; ++s) {
        const double t0 = (k + s / 10.0) * control_period;
        engine::integrate(quad, x, t0, t0 + control_period / 10.0);
        max_speed = std::max(max_speed, std::hypot(x[2], x[3]));
        const Vec2 p(x[0], x[1]);
        max_progress = std::max(max_progress, (p - start).dot(dir));
        const double err = (p - waypoint).norm();
        if (err <= 0.1 && settled_at < 0.0) settled_at = (k + (s + 1) / 10.0) * control_period;
        if (err > 0.1) settled_at = -1.0;  // must stay within 0.1 m once settled
      }
    }
    INFO("direction " << angle << ": max speed " << max_speed << ", settled at " << settled_at << ", overshoot "
                      << max_progress - 15.0);
    CHECK(max_speed <= params.max_speed * 1.02);
    CHECK(max_speed >= params.max_speed * 0.9);  // it does use its top speed
    CHECK(settled_at >= 0.0);
    CHECK(settled_at <= 8.0);
    CHECK(max_progress - 15.0 < 0.5);
    CHECK(max_tilt <= params.max_tilt + 1e-12);
  }
}

TEST_CASE("quadrotor: hovering at the waypoint commands level attitude", "[quadrotor]") {
  const std::vector<double> x{3.0, 4.0, 0.0, 0.0, 0.0, 0.0};
  const QuadrotorCommand c = models::motion::waypoint_control(x, Vec2(3.0, 4.0), QuadrotorParams{});
  CHECK(c.pitch == 0.0);
  CHECK(c.roll == 0.0);
}
