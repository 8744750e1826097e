// Cost of one control period of the controller's side (the extended
// controller with both observers, the trajectory, the contact-mode
// supervisor), on readings recorded from the plant: the target is < 25 % of a
// bare Bullet step of the arm-on-table world (about 3 us of 13). Measured
// 2.8 us (4.6 us before one forward pass gave tool point and Jacobian, one
// Newton-Euler pass C q_dot + g, and the IK stopped trying far branches),
// medians of 10 repetitions interleaved with the old binary on the 2-core
// machine; about 60 % of it is KDL's mass matrix and Newton-Euler pass
// (docs/performance.md).
// Run: build/bench/control_bench

#include <benchmark/benchmark.h>

#include "app/scenario_loader.h"
#include "app/session.h"

namespace seabed {
namespace {

void ExtendedControllerPeriod(benchmark::State& state) {
  Scenario scenario = load_scenario(std::string(SEABED_SOURCE_ROOT) + "/assets/scenarios/table_contact.json");
  Session session(scenario);
  // Readings of 3 s of the real run, replayed through a second controller.
  std::vector<SensorReadings> readings;
  for (int k = 0; k < 3000 && session.step(); ++k) readings.push_back(session.plant().readings());
  const RobotDescription robot = load_robot_description(scenario.robot);
  Controller controller(robot, scenario.controller);
  controller.reset(readings.front());
  Trajectory trajectory(scenario.trajectory, controller.model(), robot);
  ContactSupervisor supervisor(scenario.supervisor, robot.torque_limits());
  MotorCommand command;
  std::size_t k = 0;
  for (auto _ : state) {
    const SensorReadings& r = readings[k % readings.size()];
    const Reference& ref = trajectory.update(r.time_s, controller.estimate(r).tool_position_m);
    const ControlOutput& out = controller.update(r, ref);
    const SupervisorState& s = supervisor.apply(r.time_s, out, ref);
    controller.to_motor_command(s.tau_m_Nm, &command);
    benchmark::DoNotOptimize(command.motor_torque_Nm.data());
    ++k;
  }
}

BENCHMARK(ExtendedControllerPeriod)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace seabed

BENCHMARK_MAIN();
