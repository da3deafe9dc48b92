#include <cmath>
#include <numbers>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/continuous_system.hpp"
#include "engine/random_stream.hpp"
#include "models/motion/dubins_car.hpp"

using models::motion::DubinsCar;
using models::motion::DubinsControl;
using models::motion::DubinsLimits;
using models::motion::Vec2;

TEST_CASE("Dubins car: exact flow agrees with Odeint to 1e-7", "[dubins]") {
  const std::vector<DubinsControl> controls{{1.0, 0.0}, {1.0, 4.0}, {0.5, -2.0}, {0.8, 1e-7}, {0.7, 0.005}, {0.0, 0.0}, {0.3, 1.2}};
  engine::IntegrationOptions numeric;
  numeric.force_numeric = true;
  numeric.abs_tolerance = 1e-12;
  numeric.rel_tolerance = 1e-12;
  for (const DubinsControl& c : controls) {
    const DubinsCar car(c);
    std::vector<double> exact{1.0, -2.0, 0.7}, odeint = exact;
    engine::integrate(car, exact, 0.0, 3.0);
    engine::integrate(car, odeint, 0.0, 3.0, {}, numeric);
    INFO("speed " << c.speed << " turn rate " << c.turn_rate);
    for (int i = 0; i < 3; ++i) CHECK(exact[i] == Approx(odeint[i]).margin(1e-7).epsilon(0));
  }
}

TEST_CASE("Dubins car: a constant turn traces the analytic circle", "[dubins]") {
  const double v = 0.8, w = 2.0, radius = v / w, h0 = std::numbers::pi / 4.0;
  const Vec2 p0(1.0, 2.0);
  // Turning left: the centre is one radius to the left of the heading.
  const Vec2 centre = p0 + radius * Vec2(-std::sin(h0), std::cos(h0));
  const DubinsCar car({v, w});
  for (double t : {0.1, 0.5, 1.0, std::numbers::pi / w, 2.0 * std::numbers::pi / w, 7.3}) {
    std::vector<double> x{p0.x(), p0.y(), h0};
    car.flow(std::vector<double>{p0.x(), p0.y(), h0}, t, x);
    const Vec2 p(x[0], x[1]);
    INFO("t = " << t);
    CHECK((p - centre).norm() == Approx(radius).margin(1e-12).epsilon(0));
    CHECK(x[2] == Approx(h0 + w * t).margin(1e-12).epsilon(0));
    // Angle swept around the centre equals w t: the position is the rotated start offset.
    const Vec2 r0 = p0 - centre;
    const Vec2 expected = centre + Vec2(std::cos(w * t) * r0.x() - std::sin(w * t) * r0.y(),
                                        std::sin(w * t) * r0.x() + std::cos(w * t) * r0.y());
    CHECK((p - expected).norm() < 1e-12);
  }
  // Half a turn: displaced by one diameter, perpendicular to the start heading.
  std::vector<double> x(3);
  car.flow(std::vector<double>{0.0, 0.0, 0.0}, std::numbers::pi / w, x);
  CHECK(x[0] == Approx(0.0).margin(1e-12).epsilon(0));
  CHECK(x[1] == Approx(2.0 * radius).margin(1e-12).epsilon(0));
}

TEST_CASE("Dubins car: zero turn rate is a straight line, and tiny turn rates are continuous", "[dubins]") {
  std::vector<double> x(3), y(3);
  DubinsCar({0.7, 0.0}).flow(std::vector<double>{1.0, 1.0, 0.3}, 2.0, x);
  CHECK(x[0] == Approx(1.0 + 1.4 * std::cos(0.3)).margin(1e-14).epsilon(0));
  CHECK(x[1] == Approx(1.0 + 1.4 * std::sin(0.3)).margin(1e-14).epsilon(0));
  CHECK(x[2] == 0.3);
  DubinsCar({0.7, 1e-10}).flow(std::vector<double>{1.0, 1.0, 0.3}, 2.0, y);
  for (int i = 0; i < 3; ++i) CHECK(y[i] == Approx(x[i]).margin(1e-9).epsilon(0));
}

TEST_CASE("Dubins car: tracked controls are always admissible and behave at the extremes", "[dubins]") {
  const DubinsLimits limits;  // 1 m/s, 0.25 m
  engine::RandomStream rng(3, {1});
  for (int i = 0; i < 10000; ++i) {
    const Vec2 desired(rng.uniform(-2, 2), rng.uniform(-2, 2));
    const double heading = rng.uniform(-10, 10);
    const DubinsControl c = models::motion::track_velocity(Vec2::Zero(), heading, desired, limits, 0.1);
    REQUIRE(c.speed >= 0.0);
    REQUIRE(c.speed <= limits.max_speed);
    REQUIRE(std::abs(c.turn_rate) <= c.speed / limits.min_turning_radius + 1e-12);
    REQUIRE(c.speed <= desired.norm() + 1e-12);
  }
  // Aligned: full desired speed, no turn.
  const DubinsControl aligned = models::motion::track_velocity(Vec2::Zero(), 0.5, 0.6 * Vec2(std::cos(0.5), std::sin(0.5)),
                                                               limits, 0.1);
  CHECK(aligned.speed == Approx(0.6));
  CHECK(aligned.turn_rate == Approx(0.0).margin(1e-12).epsilon(0));
  // Small error: aligns within one period exactly when the limit allows.
  const DubinsControl small = models::motion::track_velocity(Vec2::Zero(), 0.0, Vec2(std::cos(0.1), std::sin(0.1)), limits, 0.1);
  CHECK(small.turn_rate == Approx(1.0));
  // Desired velocity behind the car: keeps moving (a stopped Dubins car cannot turn) and
  // turns at the tightest admissible radius.
  const DubinsControl behind = models::motion::track_velocity(Vec2::Zero(), 0.0, Vec2(-1.0, 0.1), limits, 0.1);
  CHECK(behind.speed > 0.0);
  CHECK(behind.speed / std::abs(behind.turn_rate) == Approx(limits.min_turning_radius));
  CHECK(behind.turn_rate > 0.0);  // the shorter way round is to the left
  // Zero desired velocity: stop.
  const DubinsControl stop = models::motion::track_velocity(Vec2::Zero(), 1.0, Vec2::Zero(), limits, 0.1);
  CHECK(stop.speed == 0.0);
  CHECK(stop.turn_rate == 0.0);
}

TEST_CASE("Dubins car: clamp_control and scale_speed keep the limits", "[dubins]") {
  const DubinsLimits limits;
  const DubinsControl c = models::motion::clamp_control({2.0, -10.0}, limits);
  CHECK(c.speed == 1.0);
  CHECK(c.turn_rate == Approx(-4.0));
  CHECK(models::motion::clamp_control({-1.0, 1.0}, limits).speed == 0.0);
  CHECK(models::motion::clamp_control({-1.0, 1.0}, limits).turn_rate == 0.0);
  const DubinsControl s = models::motion::scale_speed({1.0, 4.0}, 0.9);
  CHECK(s.speed == Approx(0.9));
  CHECK(s.speed / s.turn_rate == Approx(0.25));
}
