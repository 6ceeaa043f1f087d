// Schemas of other tools (tests/recorder/schema/data/*.idl, written by hand in their styles: ROS 2's
// rosidl, Foxglove, a device vendor), payloads written with Fast CDR.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sbnav/recorder/schema/cdr.hpp"

namespace sch = sbnav::recorder::schema;
using json = nlohmann::json;
using FastCdr = eprosima::fastcdr::Cdr;

namespace {

std::string read_schema(const std::string& name) {
  std::ifstream in(std::filesystem::path(SBNAV_SOURCE_DIR) / "tests/recorder/schema/data" / name);
  EXPECT_TRUE(in.good()) << name;
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class Writer {
 public:
  explicit Writer(bool big_endian)
      : buffer_(1 << 16, '\0'),
        fast_buffer_(buffer_.data(), buffer_.size()),
        cdr_(fast_buffer_, big_endian ? FastCdr::BIG_ENDIANNESS : FastCdr::LITTLE_ENDIANNESS,
             FastCdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  FastCdr& cdr() { return cdr_; }
  std::vector<uint8_t> bytes() const {
    return std::vector<uint8_t>(
        buffer_.begin(), buffer_.begin() + static_cast<long>(cdr_.getSerializedDataLength()));
  }

 private:
  std::vector<char> buffer_;
  eprosima::fastcdr::FastBuffer fast_buffer_;
  FastCdr cdr_;
};

std::vector<uint8_t> pose_payload(bool big) {
  Writer w(big);
  auto& c = w.cdr();
  c << int32_t{1700000000} << uint32_t{999999999} << std::string("map");
  c << 1.0 << -2.0 << 3.5;        // position
  c << 0.0 << 0.0 << 0.6 << 0.8;  // orientation
  double cov[36];
  for (int i = 0; i < 36; ++i) cov[i] = 0.25 * i;
  c.serializeArray(cov, 36);
  return w.bytes();
}

json pose_json() {
  json cov = json::array();
  for (int i = 0; i < 36; ++i) cov.push_back(0.25 * i);
  return {
      {"header", {{"stamp", {{"sec", 1700000000}, {"nanosec", 999999999}}}, {"frame_id", "map"}}},
      {"pose",
       {{"pose",
         {{"position", {{"x", 1.0}, {"y", -2.0}, {"z", 3.5}}},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.6}, {"w", 0.8}}}}},
        {"covariance", cov}}}};
}

std::vector<uint8_t> cloud_payload(bool big) {
  Writer w(big);
  auto& c = w.cdr();
  c << uint32_t{12} << uint32_t{500} << std::string("sonar");
  c << 0.5 << 0.25 << -1.0 << 0.0 << 0.0 << 0.0 << 1.0;
  c << uint32_t{12} << uint32_t{3};
  c << std::string("x") << uint32_t{0} << uint32_t{7};
  c << std::string("y") << uint32_t{4} << uint32_t{7};
  c << std::string("intensity") << uint32_t{8} << uint32_t{5};
  c << std::vector<uint8_t>{0, 0, 128, 63, 0, 0, 0, 64, 255, 0, 0, 0};
  return w.bytes();
}

std::vector<uint8_t> scan_payload(bool big, uint32_t beams = 3) {
  Writer w(big);
  auto& c = w.cdr();
  c << uint32_t{42} << int64_t{-123456789012345} << 'm' << int8_t{-3} << beams;
  c << uint32_t{1} << 12.5;                         // PING
  c << uint32_t{2} << std::string("hydrophone-2");  // LISTEN
  c << uint32_t{0} << uint8_t{0xAB};                // IDLE: default case
  for (uint32_t extra = 3; extra < beams; ++extra) c << uint32_t{1} << 1.0;
  const float rotation[9] = {1.f, 0.5f, 0.25f, -1.f, -0.5f, -0.25f, 2.f, 4.f, 8.f};
  c.serializeArray(rotation, 9);
  c << true;
  return w.bytes();
}

const json kScan = json::parse(R"({
  "device_id": 42, "stamp_ns": -123456789012345, "unit": "m", "trim": -3,
  "beams": [{"_d": "PING", "range_m": 12.5}, {"_d": "LISTEN", "source": "hydrophone-2"},
            {"_d": "IDLE", "raw": 171}],
  "rotation": [[1.0, 0.5, 0.25], [-1.0, -0.5, -0.25], [2.0, 4.0, 8.0]],
  "healthy": true})");

}  // namespace

TEST(ForeignSchemas, ros2_pose_with_covariance_decodes_under_its_ros_names) {
  const auto r = sch::TypeRegistry::from_idl(read_schema("ros2_pose_with_covariance_stamped.idl"));
  EXPECT_EQ(r.constants().at("geometry_msgs::msg::Quaternion_Constants::IDENTITY_W"), 1.0);
  for (const bool big : {false, true}) {
    const auto bytes = pose_payload(big);
    for (const char* name : {"geometry_msgs/msg/PoseWithCovarianceStamped",
                             "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"}) {
      const json j = sch::decode_cdr(r, name, bytes.data(), bytes.size());
      EXPECT_EQ(j, pose_json()) << j.dump();
      EXPECT_EQ(*sch::find_field(j, "pose.pose.orientation.w"), 0.8);
      EXPECT_EQ(*sch::find_field(j, "pose.covariance[35]"), 8.75);
      EXPECT_EQ(*sch::find_field(j, "header.frame_id"), "map");
    }
    EXPECT_EQ(sch::encode_cdr(r, "geometry_msgs::msg::PoseWithCovarianceStamped", pose_json(),
                              big ? sch::Endianness::big : sch::Endianness::little),
              bytes);
  }
  // Header alone: the struct nested in the others is a message type too.
  Writer w(false);
  w.cdr() << int32_t{-1} << uint32_t{0} << std::string("");
  const auto h = w.bytes();
  EXPECT_EQ(sch::decode_cdr(r, "std_msgs::msg::Header", h.data(), h.size()),
            json::parse(R"({"stamp": {"sec": -1, "nanosec": 0}, "frame_id": ""})"));
}

TEST(ForeignSchemas, foxglove_point_cloud_decodes_enums_and_sequences_of_structs) {
  const auto r = sch::TypeRegistry::from_idl(read_schema("foxglove_point_cloud.idl"));
  EXPECT_EQ(r.find_enum("foxglove::NumericType")->find(8)->name, "FLOAT64");
  const json expected = json::parse(R"({
    "timestamp": {"sec": 12, "nsec": 500}, "frame_id": "sonar",
    "pose": {"position": {"x": 0.5, "y": 0.25, "z": -1.0},
             "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
    "point_stride": 12,
    "fields": [{"name": "x", "offset": 0, "type": "FLOAT32"},
               {"name": "y", "offset": 4, "type": "FLOAT32"},
               {"name": "intensity", "offset": 8, "type": "UINT32"}],
    "data": [0, 0, 128, 63, 0, 0, 0, 64, 255, 0, 0, 0]})");
  for (const bool big : {false, true}) {
    const auto bytes = cloud_payload(big);
    EXPECT_EQ(sch::decode_cdr(r, "foxglove::PointCloud", bytes.data(), bytes.size()), expected);
    EXPECT_EQ(sch::encode_cdr(r, "foxglove::PointCloud", expected,
                              big ? sch::Endianness::big : sch::Endianness::little),
              bytes);
  }
}

TEST(ForeignSchemas, vendor_scan_decodes_unions_inheritance_and_2d_arrays) {
  const auto r = sch::TypeRegistry::from_idl(read_schema("vendor_sonar_scan.idl"));
  const auto* scan = r.find_struct("vendor::sonar::Scan");
  ASSERT_NE(scan, nullptr);
  EXPECT_TRUE(scan->keyed);
  EXPECT_EQ(scan->members[2].type->bound, 4u);
  for (const bool big : {false, true}) {
    const auto bytes = scan_payload(big);
    EXPECT_EQ(sch::decode_cdr(r, "vendor::sonar::Scan", bytes.data(), bytes.size()), kScan);
    EXPECT_EQ(sch::encode_cdr(r, "vendor::sonar::Scan", kScan,
                              big ? sch::Endianness::big : sch::Endianness::little),
              bytes);
  }
  const auto five = scan_payload(false, 5);
  EXPECT_THROW(sch::decode_cdr(r, "vendor::sonar::Scan", five.data(), five.size()), sch::CdrError);
  json too_long = kScan;
  too_long["beams"][1]["source"] = "a hydrophone name";  // 17 > string<16>
  EXPECT_THROW(sch::encode_cdr(r, "vendor::sonar::Scan", too_long), sch::SchemaError);
  json wrong_member = kScan;
  wrong_member["beams"][0] = {{"_d", "PING"}, {"source", "x"}};
  EXPECT_THROW(sch::encode_cdr(r, "vendor::sonar::Scan", wrong_member), sch::SchemaError);
}
