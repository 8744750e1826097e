#include "description/robot_description.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "description/input_error.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

const std::filesystem::path kRobotDir =
    std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5";
const std::filesystem::path kUrdf = kRobotDir / "biorob_x5.urdf";

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A copy of the shipped description in a temporary folder, with edits.
class BrokenDescription : public testing::TestFolder {
 protected:
  BrokenDescription() : TestFolder("seabed_broken_") {}

  void SetUp() override {
    TestFolder::SetUp();
    std::filesystem::copy(kRobotDir / "meshes", dir_ / "meshes");
    urdf_ = read(kUrdf);
    drives_ = read(kRobotDir / "biorob_x5.drives.json");
  }

  // Loads the edited copy and returns the error message (empty if it loaded).
  std::string load_error() {
    write(dir_ / "robot.urdf", urdf_);
    write(dir_ / "robot.drives.json", drives_);
    try {
      load_robot_description(dir_ / "robot.urdf");
    } catch (const InputError& error) {
      return error.what();
    }
    return "";
  }

  std::string urdf_;
  std::string drives_;
};

TEST(RobotDescription, ShippedBioRobLoadsWithTheLinkTableOfTheDesign) {
  const RobotDescription robot = load_robot_description(kUrdf);
  ASSERT_EQ(robot.dof(), 4);
  const double masses[] = {2.58, 1.42, 0.66, 0.18};
  const double lengths[] = {0.28, 0.31, 0.31, 0.17};
  const double izz_e5[] = {1419.69, 184.56, 51.88, 5.67};
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(robot.links[i].mass_kg, masses[i]);
    EXPECT_NEAR(robot.links[i].inertia_kgm2(2, 2), izz_e5[i] * 1e-5, 1e-12);
    // The next joint (or the tool point) sits at (0, 0, l) in the link frame.
    const Eigen::Vector3d next = i + 1 < 4 ? robot.joints[i + 1].origin.translation()
                                           : robot.tool_in_last_link.translation();
    EXPECT_LT((next - Eigen::Vector3d(0, 0, lengths[i])).norm(), 1e-12) << "link " << i + 1;
    // Every centre of mass lies along the link, between its joints.
    EXPECT_GT(robot.links[i].com_m.z(), 0.0);
    EXPECT_LT(robot.links[i].com_m.z(), lengths[i]);
  }
  EXPECT_EQ(robot.joints[0].axis, Eigen::Vector3d::UnitZ());
  for (int i = 1; i < 4; ++i) EXPECT_EQ(robot.joints[i].axis, Eigen::Vector3d::UnitY());
  EXPECT_EQ(robot.tool_frame, "tcp");
}

TEST(RobotDescription, JointStiffnessFromPulleySpringsEqualsTheIdentifiedValues) {
  // k_e = R_s^2 (k1 + k2) (paper eq. 3) must give the drive data's 45, 40, 25, 15 Nm/rad.
  const RobotDescription robot = load_robot_description(kUrdf);
  const double expected[] = {45.0, 40.0, 25.0, 15.0};
  const double damping[] = {0.22, 0.18, 0.12, 0.14};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(robot.drives[i].stiffness_Nm_per_rad, expected[i], 1e-9);
    EXPECT_DOUBLE_EQ(robot.drives[i].damping_Nms_per_rad, damping[i]);
    EXPECT_DOUBLE_EQ(robot.drives[i].tendon_ratio, 2.0);
  }
  EXPECT_DOUBLE_EQ(robot.tendon_coupling(2, 1), 0.5);
  EXPECT_DOUBLE_EQ(robot.tendon_coupling(1, 2), 0.0);
}

TEST(RobotDescription, ShippedUrdfPassesUrdfdomsCheckUrdfTool) {
  const std::string command = "check_urdf '" + kUrdf.string() + "' > /dev/null 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

TEST_F(BrokenDescription, UnmodifiedCopyLoads) { EXPECT_EQ(load_error(), ""); }

TEST_F(BrokenDescription, JointNamingAMissingLinkIsRefused) {
  urdf_ = replaced(urdf_, "<child link=\"link3\"/>", "<child link=\"link3x\"/>");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.urdf"), std::string::npos) << error;
  EXPECT_NE(error.find("could not parse"), std::string::npos) << error;
}

TEST_F(BrokenDescription, NegativeMassIsRefusedNamingTheLink) {
  urdf_ = replaced(urdf_, "<mass value=\"0.66\"/>", "<mass value=\"-0.66\"/>");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.urdf: link 'link3'/inertial/mass"), std::string::npos) << error;
}

TEST_F(BrokenDescription, NonPositiveDefiniteInertiaIsRefused) {
  urdf_ = replaced(urdf_, "ixx=\"0.0084127\"", "ixx=\"-0.0084127\"");
  const std::string error = load_error();
  EXPECT_NE(error.find("link 'link3'/inertial/inertia"), std::string::npos) << error;
  EXPECT_NE(error.find("positive definite"), std::string::npos) << error;
}

// Issue 17: the plant took only the diagonal of a non-diagonal inertia in the
// release build (an assert, compiled out). Refused at load now, from an ixy
// and from a rotated inertial frame alike.
TEST_F(BrokenDescription, AnInertiaThatIsNotDiagonalInTheLinkAxesIsRefused) {
  const std::string original = urdf_;
  urdf_ = replaced(original, "ixx=\"0.0084127\" iyy=\"0.0081242\" izz=\"0.0005188\" ixy=\"0\"",
                   "ixx=\"0.0084127\" iyy=\"0.0081242\" izz=\"0.0005188\" ixy=\"0.0001\"");
  std::string error = load_error();
  EXPECT_NE(error.find("link 'link3'/inertial/inertia"), std::string::npos) << error;
  EXPECT_NE(error.find("must be diagonal"), std::string::npos) << error;
  urdf_ = original;
  const std::size_t at = urdf_.find("<origin", urdf_.find("<link name=\"link3\">"));  // its inertial origin
  ASSERT_NE(at, std::string::npos);
  urdf_.insert(urdf_.find("/>", at), " rpy=\"0.3 0 0\"");
  error = load_error();
  EXPECT_NE(error.find("must be diagonal"), std::string::npos) << error;
}

TEST_F(BrokenDescription, InertiaNoRigidBodyCanHaveIsRefused) {
  urdf_ = replaced(urdf_, "izz=\"0.0018456\"", "izz=\"0.05\"");
  const std::string error = load_error();
  EXPECT_NE(error.find("link 'link2'"), std::string::npos) << error;
  EXPECT_NE(error.find("triangle inequality"), std::string::npos) << error;
}

TEST_F(BrokenDescription, DriveDataForAnUnknownJointIsRefused) {
  drives_ = replaced(drives_, "\"joint\": \"joint4\"", "\"joint\": \"wrist\"");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.drives.json: /drives/3/joint"), std::string::npos) << error;
  EXPECT_NE(error.find("'wrist'"), std::string::npos) << error;
}

TEST_F(BrokenDescription, JointWithoutDriveDataIsRefused) {
  // The wrist's drive entry taken out: three drives for four joints.
  nlohmann::json drives = nlohmann::json::parse(drives_);
  ASSERT_EQ(drives["drives"].size(), 4u);
  ASSERT_EQ(drives["drives"][3]["joint"], "joint4");
  drives["drives"].erase(3);
  drives_ = drives.dump(2);
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.drives.json: /drives"), std::string::npos) << error;
  EXPECT_NE(error.find("no drive for joint 'joint4'"), std::string::npos) << error;
}

TEST_F(BrokenDescription, JointWithTwoDrivesIsRefused) {
  drives_ = replaced(drives_, "\"joint\": \"joint4\"", "\"joint\": \"joint3\"");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.drives.json: /drives/3/joint"), std::string::npos) << error;
  EXPECT_NE(error.find("joint 'joint3' has two drives"), std::string::npos) << error;
}

TEST_F(BrokenDescription, MalformedXmlIsRefused) {
  urdf_ = replaced(urdf_, "</robot>", "");
  EXPECT_NE(load_error().find("robot.urdf"), std::string::npos);
}

TEST_F(BrokenDescription, MalformedDriveJsonIsRefused) {
  drives_ = replaced(drives_, "\"gear_ratio\": 50.0,", "\"gear_ratio\": 50.0,,");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.drives.json"), std::string::npos) << error;
  EXPECT_NE(error.find("malformed JSON"), std::string::npos) << error;
}

TEST_F(BrokenDescription, UnknownDriveKeyIsRefusedAsATypo) {
  drives_ = replaced(drives_, "\"gear_ratio\": 50.0,", "\"gear_ration\": 50.0,");
  const std::string error = load_error();
  EXPECT_NE(error.find("/drives/0/gear_ration: unknown key"), std::string::npos) << error;
}

TEST_F(BrokenDescription, UrdfEffortThatDisagreesWithTheDriveLimitIsRefused) {
  urdf_ = replaced(urdf_, "effort=\"3.0\"", "effort=\"30.0\"");
  const std::string error = load_error();
  EXPECT_NE(error.find("joint 'joint4'/limit/effort"), std::string::npos) << error;
}

TEST_F(BrokenDescription, CouplingThatIsNotUnitLowerTriangularIsRefused) {
  drives_ = replaced(drives_, "[0.0, 1.0, 0.0, 0.0]", "[0.0, 1.0, 0.3, 0.0]");
  EXPECT_NE(load_error().find("/tendon_coupling"), std::string::npos);
}

TEST_F(BrokenDescription, MissingMeshFileIsRefused) {
  urdf_ = replaced(urdf_, "meshes/link2.obj", "meshes/nothing.obj");
  const std::string error = load_error();
  EXPECT_NE(error.find("link 'link2'/visual[0]/mesh"), std::string::npos) << error;
}

TEST_F(BrokenDescription, MissingDriveFileIsRefused) {
  write(dir_ / "robot.urdf", urdf_);
  try {
    load_robot_description(dir_ / "robot.urdf");
    FAIL() << "loaded without a drives file";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("robot.drives.json"), std::string::npos);
  }
}

TEST_F(BrokenDescription, NegativeFrictionIsRefused) {
  drives_ = replaced(drives_, "\"coulomb_Nm\": 0.2", "\"coulomb_Nm\": -0.2");
  const std::string error = load_error();
  EXPECT_NE(error.find("/drives/2/friction/coulomb_Nm"), std::string::npos) << error;
}

// Issue 17: the engine checks these with SEABED_CHECK (the friction step's
// positive rotor inertia, SeaDrives' n x n coupling); user input must never
// reach them, so the loader refuses them first.
TEST_F(BrokenDescription, ARotorInertiaOfZeroIsRefused) {
  drives_ = replaced(drives_, "\"rotor_inertia_reflected_kgm2\": 0.05,", "\"rotor_inertia_reflected_kgm2\": 0.0,");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.drives.json: /drives/0/rotor_inertia_reflected_kgm2"), std::string::npos) << error;
}

TEST_F(BrokenDescription, ACouplingOfTheWrongSizeIsRefused) {
  drives_ = replaced(drives_, "    [0.0, 0.5, 0.5, 1.0]\n", "");
  drives_ = replaced(drives_, "[0.0, 0.5, 1.0, 0.0],", "[0.0, 0.5, 1.0, 0.0]");
  const std::string error = load_error();
  EXPECT_NE(error.find("robot.drives.json: /tendon_coupling: expected a 4x4"), std::string::npos) << error;
}

}  // namespace
}  // namespace seabed
