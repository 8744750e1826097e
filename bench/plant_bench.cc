// Cost of one 1 ms control period of the arm-on-table world, same substeps:
//   BareBullet  - Bullet alone on the same trajectory: the joint torques the plant
//                 produced, recorded once per period and replayed (held over the
//                 period's substeps), world.step() per substep;
//   Plant       - the plant: drives (springs, rotors, friction), Bullet, sensors,
//                 divergence checks and ground truth.
//   DrivesAndSensorsOnly - the plant's own work alone (springs, rotors, sensors).
// Plant / BareBullet is what the drives and sensors cost on top; Bullet's cost
// varies with the contact state by more than that, so DrivesAndSensorsOnly /
// BareBullet is the figure to read.
// Run: build/bench/plant_bench  (figures in the closing notes and docs/performance.md)

#include <benchmark/benchmark.h>

#include "control/robot_model.h"
#include "description/resources.h"
#include "engine/plant.h"

namespace seabed {
namespace {

// The gripper pressing on a table with braked rotors, settled for 1 s.
std::unique_ptr<Plant> pressing_plant() {
  static const RobotDescription robot = load_robot_description(
      std::string(SEABED_SOURCE_ROOT) + "/" + kDefaultRobotPath);
  const JointVector q = (JointVector(4) << 0.0, 0.9, 1.2, 0.9).finished();
  RobotModel model(robot);
  const double top = model.tool_pose(q).translation().z() + 0.01;
  PlantConfig config;
  config.initial_q_rad = q;
  config.drive_mode = DriveMode::kLocked;
  ObstacleSpec table;
  table.name = "table";
  table.box_size_m = Eigen::Vector3d(0.6, 0.8, 0.04);
  table.pose.translation() = Eigen::Vector3d(0.55, 0.0, top - 0.02);
  config.obstacles.push_back(table);
  auto plant = std::make_unique<Plant>(robot, config);
  const MotorCommand none{JointVector::Zero(4)};
  for (int k = 0; k < 1000; ++k) plant->step(none);
  return plant;
}

constexpr int kPeriods = 20000;

void BareBullet(benchmark::State& state) {
  // The torque sequence of a plant run from the same start.
  std::vector<JointVector> torques;
  {
    auto recorder = pressing_plant();
    const MotorCommand none{JointVector::Zero(4)};
    for (int k = 0; k < kPeriods; ++k) {
      recorder->step(none);
      torques.push_back(recorder->truth().tau_joint_Nm);
    }
  }
  auto plant = pressing_plant();
  const double dt = plant->config().control_period_s / plant->config().substeps;
  std::size_t k = 0;
  for (auto _ : state) {
    for (int s = 0; s < plant->config().substeps; ++s) {
      plant->world().add_joint_torques(torques[k]);
      plant->world().step(dt);
    }
    benchmark::DoNotOptimize(plant->world().contacts().data());
    ++k;
  }
  state.counters["contacts"] = static_cast<double>(plant->world().contacts().size());
  state.counters["substeps"] = plant->config().substeps;
}

void FullPlant(benchmark::State& state) {
  auto plant = pressing_plant();
  const MotorCommand none{JointVector::Zero(4)};
  for (auto _ : state) {
    plant->step(none);
    benchmark::DoNotOptimize(plant->readings().joint_position_rad.data());
  }
  state.counters["contacts"] = static_cast<double>(plant->truth().contacts.size());
  state.counters["substeps"] = plant->config().substeps;
}

// What the plant adds to Bullet per period, measured alone: the spring and
// rotor updates of every substep and one sensor read.
void DrivesAndSensorsOnly(benchmark::State& state) {
  auto plant = pressing_plant();
  const RobotDescription& robot = plant->world().description();
  SeaDrives drives(DriveParams::from(robot));
  drives.reset(plant->drives().state().phi_rad);
  Sensors sensors(robot, SensorConfig{});
  SensorReadings readings;
  const JointVector q = plant->truth().q_rad, q_dot = plant->truth().q_dot_rad_per_s;
  const JointVector tau_m = plant->truth().tau_m_Nm;
  const double dt = plant->config().control_period_s / plant->config().substeps;
  for (auto _ : state) {
    for (int s = 0; s < plant->config().substeps; ++s) {
      benchmark::DoNotOptimize(drives.update_springs(q, q_dot).data());
      drives.step_rotors(dt, tau_m);
    }
    sensors.read(0.0, plant->truth().theta_motor_rad, q, tau_m, &readings);
    benchmark::DoNotOptimize(readings.joint_position_rad.data());
  }
}

BENCHMARK(DrivesAndSensorsOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BareBullet)->Unit(benchmark::kMicrosecond)->Iterations(kPeriods);
BENCHMARK(FullPlant)->Unit(benchmark::kMicrosecond)->Iterations(kPeriods);

}  // namespace
}  // namespace seabed

BENCHMARK_MAIN();
