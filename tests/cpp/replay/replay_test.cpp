// Recorded flights' inputs (issue 12): telemetry interpolation (a sample's own time gives its exact
// values; linear position, slerp attitude, wrapped course), the native CSV's and PX4 ulog2csv's
// columns and their errors, geodetic positions, and the calibration and mount files' round trips.
// The end-to-end round trip (fly --record, then replay) is tests/cli/replay_check.sh and
// tests/python/test_replay.py.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "csv_reader.hpp"
#include "recording.hpp"
#include "sightline/types.hpp"
#include "telemetry.hpp"

namespace sightline::sim::detail {
namespace {

namespace fs = std::filesystem;

class ReplayInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sightline-replay-test-" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // The Error's message when f throws one, else "".
  template <class F>
  static std::string error_of(F&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(ReplayInputs, SampleTimesGiveTheSamplesExactly) {
  const fs::path p =
      write("t.csv",
            "time,north,east,down,roll_rad,pitch_rad,yaw_rad,course_rad,ground_speed\n"
            "0,0.1,-200,-40,0.01,0.02,1.5707963267948966,1.5707963267948966,13\n"
            "0.066666666666666666,0.30000000000000004,-199.13333333333333,-40.5,-0.01,0.03,1.6,1."
            "58,13.5\n");
  const Telemetry t = Telemetry::read(p);
  const TelemetrySample s = t.at(1.0 / 15);
  EXPECT_EQ(s.pose.position.x(), 0.30000000000000004);
  EXPECT_EQ(s.pose.position.y(), -199.13333333333333);
  EXPECT_EQ(s.pose.roll, -0.01);
  EXPECT_EQ(s.pose.pitch, 0.03);
  EXPECT_EQ(s.pose.yaw, 1.6);
  EXPECT_EQ(*s.course, 1.58);
  EXPECT_EQ(s.airspeed, 13.5);  // no airspeed column: the ground speed
  EXPECT_EQ(t.at(0).pose.yaw, 1.5707963267948966);
}

TEST_F(ReplayInputs, BetweenSamplesPositionIsLinearAndAttitudeSlerped) {
  const fs::path p =
      write("t.csv",
            "time,north,east,down,roll_deg,pitch_deg,yaw_deg,course_deg,ground_speed\n"
            "10,0,0,-40,0,0,170,179,10\n"
            "11,10,-4,-42,0,0,-170,-179,12\n");
  const Telemetry t = Telemetry::read(p);
  const TelemetrySample s = t.at(10.25);
  EXPECT_NEAR(s.pose.position.x(), 2.5, 1e-12);
  EXPECT_NEAR(s.pose.position.y(), -1.0, 1e-12);
  EXPECT_NEAR(s.pose.position.z(), -40.5, 1e-12);
  // Through north-west... south: the short way across +-180 degrees, for yaw and course alike.
  EXPECT_NEAR(wrap_angle(s.pose.yaw - 175 * std::numbers::pi / 180), 0, 1e-12);
  EXPECT_NEAR(std::abs(t.at(10.5).pose.yaw), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(*s.course - 179.5 * std::numbers::pi / 180), 0, 1e-12);
  EXPECT_NEAR(s.ground_speed, 10.5, 1e-12);
  EXPECT_NEAR(s.pose.roll, 0, 1e-12);
  EXPECT_NEAR(s.pose.pitch, 0, 1e-12);
  const std::string outside = error_of([&] { t.at(11.5); });
  EXPECT_NE(outside.find("time 11.5 s is outside the telemetry log (10 to 11 s)"),
            std::string::npos)
      << outside;
}

TEST_F(ReplayInputs, QuaternionsAndGimbalColumns) {
  // A 90-degree yaw as w, x, y, z = cos 45, 0, 0, sin 45; gimbal 10 degrees down.
  const fs::path p =
      write("t.csv",
            "time,north,east,down,qw,qx,qy,qz,gimbal_azimuth_deg,gimbal_elevation_deg\n"
            "0,0,0,-40,0.7071067811865476,0,0,0.7071067811865476,0,-10\n"
            "1,0,13,-40,0.7071067811865476,0,0,0.7071067811865476,0,-10\n");
  const Telemetry t = Telemetry::read(p);
  EXPECT_FALSE(t.has_navigation());
  ASSERT_TRUE(t.has_gimbal());
  const TelemetrySample s = t.at(0.5);
  EXPECT_NEAR(s.pose.yaw, std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(s.pose.pitch, 0, 1e-12);
  EXPECT_NEAR((*s.gimbal).y(), -10 * std::numbers::pi / 180, 1e-15);
}

TEST_F(ReplayInputs, GeodeticRowsAboutTheFirstRowOrAnOrigin) {
  const fs::path p = write("t.csv",
                           "time,lat_deg,lon_deg,alt_m,roll_rad,pitch_rad,yaw_rad\n"
                           "0,47.0,8.0,500,0,0,0\n"
                           "1,47.001,8.001,510,0,0,0\n");
  const TelemetrySample first = Telemetry::read(p).at(0);
  EXPECT_EQ(first.pose.position, Eigen::Vector3d::Zero());
  const TelemetrySample s = Telemetry::read(p).at(1);
  EXPECT_NEAR(s.pose.position.x(), 111.2, 0.2);   // a thousandth of a degree of latitude at 47 N
  EXPECT_NEAR(s.pose.position.y(), 76.0, 0.2);    // of longitude: cos 47 as much
  EXPECT_NEAR(s.pose.position.z(), -10.0, 1e-9);  // 10 m higher
  const TelemetrySample o = Telemetry::read(p, GeodeticOrigin{47.001, 8.001, 0}).at(1);
  EXPECT_NEAR(o.pose.position.norm(), 510, 1e-6);
}

TEST_F(ReplayInputs, NativeCsvErrorsNameFileLineAndColumn) {
  const std::string header = "time,north,east,down,roll_rad,pitch_rad,yaw_rad\n";
  std::string e = error_of([&] {
    Telemetry::read(write("a.csv", "time,north,east,roll_rad,pitch_rad,yaw_rad\n0,0,0,0,0,0\n"));
  });
  EXPECT_NE(e.find("a.csv: missing position columns: needs north,east,down (metres, NED) or "
                   "lat_deg,lon_deg,alt_m"),
            std::string::npos)
      << e;
  e = error_of([&] { Telemetry::read(write("b.csv", "time,north,east,down\n0,0,0,0\n")); });
  EXPECT_NE(e.find("missing attitude columns"), std::string::npos) << e;
  e = error_of([&] {
    Telemetry::read(write("c.csv", header + "0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n1,0,0,0,0,0,0\n"));
  });
  EXPECT_NE(e.find("c.csv:4: column 'time': time 1 s is not after the previous row's 1 s (time "
                   "must increase)"),
            std::string::npos)
      << e;
  e = error_of([&] { Telemetry::read(write("d.csv", header + "0,0,x,0,0,0,0\n")); });
  EXPECT_NE(e.find("d.csv:2: column 'east': not a number: 'x'"), std::string::npos) << e;
  e = error_of([&] { Telemetry::read(write("e.csv", header + "0,0,0,0,0,0\n")); });
  EXPECT_NE(e.find("e.csv:2: 6 cells for 7 columns"), std::string::npos) << e;
  e = error_of([&] {
    Telemetry::read(write("f.csv", "time,north,east,down,qw,qx,qy,qz\n0,0,0,0,0,0,0,0\n"));
  });
  EXPECT_NE(e.find("is not a rotation"), std::string::npos) << e;
  e = error_of(
      [&] { Telemetry::read(write("g.csv", header + "0,0,0,0,0,0,0\n").string() + "-missing"); });
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

TEST_F(ReplayInputs, Px4FolderReadsLocalPositionAndAttitude) {
  const fs::path px4 = dir_ / "px4";
  fs::create_directories(px4);
  std::ofstream(px4 / "log_vehicle_local_position_0.csv")
      << "timestamp,x,y,z,vx,vy,vz\n1000000,0,0,-40,0,13,0\n2000000,0,13,-40,0,13,0\n";
  std::ofstream(px4 / "log_vehicle_local_position_setpoint_0.csv")
      << "timestamp,x,y,z\n0,1e9,0,0\n";
  std::ofstream(px4 / "log_vehicle_attitude_0.csv")
      << "timestamp,q[0],q[1],q[2],q[3]\n900000,0.7071067811865476,0,0,0.7071067811865476\n2100000,"
         "0.7071067811865476,0,0,0.7071067811865476\n";
  const Telemetry t = Telemetry::read(px4);
  EXPECT_EQ(t.start(), 1.0);  // where both topics have data
  EXPECT_EQ(t.end(), 2.0);
  const TelemetrySample s = t.at(1.5);
  EXPECT_NEAR(s.pose.position.y(), 6.5, 1e-12);
  EXPECT_NEAR(s.pose.yaw, std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(*s.course, std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(s.ground_speed, 13, 1e-12);
  fs::remove(px4 / "log_vehicle_attitude_0.csv");
  const std::string e = error_of([&] { Telemetry::read(px4); });
  EXPECT_NE(e.find("has no *_vehicle_attitude_0.csv"), std::string::npos) << e;
  std::ofstream(px4 / "log_vehicle_attitude_0.csv") << "timestamp,q[0],q[1],q[2]\n0,1,0,0\n";
  const std::string columns = error_of([&] { Telemetry::read(px4); });
  EXPECT_NE(columns.find("missing column 'q[3]'"), std::string::npos) << columns;
}

TEST_F(ReplayInputs, CalibrationRoundTripsEveryBit) {
  Camera c = Camera::from_fov(320, 240, 60 * std::numbers::pi / 180);
  c.cx = 161.123456789012345;
  c.distortion = {-0.123456789012345678, 0.0123, 1e-4, -2e-5, 0.000987654321};
  const Camera back = read_calibration(write("cal.yaml", calibration_text(c)));
  EXPECT_EQ(back.fx, c.fx);
  EXPECT_EQ(back.fy, c.fy);
  EXPECT_EQ(back.cx, c.cx);
  EXPECT_EQ(back.cy, c.cy);
  EXPECT_EQ(back.width, 320);
  EXPECT_EQ(back.height, 240);
  EXPECT_EQ(back.distortion, c.distortion);
  // A camera without distortion is written as OpenCV writes one (five zeros) and reads back
  // without.
  EXPECT_TRUE(read_calibration(write("plain.yaml", calibration_text(Camera::from_fov(64, 48, 1.0))))
                  .distortion.empty());
  const std::string e = error_of([&] {
    read_calibration(write("bad.yaml", "%YAML:1.0\n---\nimage_width: 320\ncamera_matrix: 3\n"));
  });
  EXPECT_NE(e.find("missing image_height"), std::string::npos) << e;
}

TEST_F(ReplayInputs, MountRoundTripsEveryBit) {
  Gimbal g;
  g.azimuth = 0.1234567890123;
  g.elevation = -5 * std::numbers::pi / 180;
  g.offset = {0.25, -0.1, 0.05};
  const Gimbal back = read_mount(write("mount.yaml", mount_text(g)));
  EXPECT_EQ(back.azimuth, g.azimuth);
  EXPECT_EQ(back.elevation, g.elevation);
  EXPECT_EQ(back.offset, g.offset);
  const std::string e =
      error_of([&] { read_mount(write("m.yaml", "azimuth_deg: 1\nazimuth_rad: 0.1\n")); });
  EXPECT_NE(e.find("give azimuth_deg or azimuth_rad, not both"), std::string::npos) << e;
}

}  // namespace
}  // namespace sightline::sim::detail
