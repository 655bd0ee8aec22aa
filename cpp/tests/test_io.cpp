// PCD and PLY reading and writing: round trips, and bad files that must raise,
// never crash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ios>
#include <random>
#include <string>

#include <unistd.h>

#include "affordpcl/io.h"
#include "synthetic.h"

namespace affordpcl::synthetic {
namespace {

namespace fs = std::filesystem;

// Each test writes into a fresh directory of its own under the system temp dir.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          ("affordpcl_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  std::string path(const std::string& name) const { return (dir / name).string(); }

  void write_bytes(const std::string& file, const std::string& bytes) const {
    std::ofstream(path(file), std::ios::binary) << bytes;
  }
  std::string read_bytes(const std::string& file) const {
    std::ifstream in(path(file), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  fs::path dir;
};

// A small unorganized cloud with distinct colours per object.
Cloud small_cloud() { return sample_surfaces(table_and_wall(), 0.02f); }

// A 320 x 240 frame with NaN where nothing was hit.
Cloud small_frame() { return render(tabletop(), {}, 0.0f, 1); }

// Same points (NaN where NaN), to within tolerance; and the same colours.
void expect_same_cloud(const Cloud& expected, const LoadedCloud& loaded, float tolerance,
                       bool colours) {
  ASSERT_EQ(loaded.size(), expected.size());
  ASSERT_EQ(loaded.points.size(), expected.points.size());
  int mismatches = 0;
  for (std::size_t i = 0; i < expected.points.size() && mismatches < 10; ++i) {
    const float a = expected.points[i], b = loaded.points[i];
    if (std::isnan(a)) {
      if (!std::isnan(b)) ADD_FAILURE() << "value " << i << " lost its NaN", ++mismatches;
    } else if (!(std::abs(a - b) <= tolerance * std::max(1.0f, std::abs(a)))) {
      ADD_FAILURE() << "value " << i << ": " << a << " became " << b, ++mismatches;
    }
  }
  if (colours) {
    EXPECT_EQ(loaded.colors, expected.colors);
  } else {
    EXPECT_TRUE(loaded.colors.empty());
  }
}

// ---- round trips ---------------------------------------------------------------

TEST_F(IoTest, PcdRoundTripAsciiAndBinary) {
  const Cloud cloud = small_cloud();
  for (bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    const std::string file = path(binary ? "b.pcd" : "a.pcd");
    save_pcd(file, cloud.view(), cloud.color_view(), binary);
    const LoadedCloud loaded = load_pcd(file);
    EXPECT_EQ(loaded.width, cloud.size());
    EXPECT_EQ(loaded.height, 1u);
    // Binary is exact; ASCII keeps 8 significant digits.
    expect_same_cloud(cloud, loaded, binary ? 0.0f : 1e-6f, true);
  }
}

TEST_F(IoTest, PcdKeepsTheOrganizedLayoutAndNaN) {
  const Cloud frame = small_frame();
  for (bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    const std::string file = path("frame.pcd");
    save_pcd(file, frame.view(), frame.color_view(), binary);
    const LoadedCloud loaded = load_pcd(file);
    EXPECT_EQ(loaded.width, 320u);
    EXPECT_EQ(loaded.height, 240u);
    expect_same_cloud(frame, loaded, binary ? 0.0f : 1e-6f, true);
  }
}

TEST_F(IoTest, PcdWithoutColoursLoadsWithoutColours) {
  const Cloud cloud = small_cloud();
  save_pcd(path("xyz.pcd"), cloud.view(), {}, true);
  expect_same_cloud(cloud, load_pcd(path("xyz.pcd")), 0.0f, false);
}

TEST_F(IoTest, PlyRoundTripBinary) {
  const Cloud cloud = small_cloud();
  save_ply(path("b.ply"), cloud.view(), cloud.color_view(), true);
  expect_same_cloud(cloud, load_ply(path("b.ply")), 0.0f, true);
  save_ply(path("b.ply"), cloud.view(), {}, true);
  expect_same_cloud(cloud, load_ply(path("b.ply")), 0.0f, false);
}

// ASCII must keep coordinates to float precision, as ASCII PCD does (1e-6
// relative); 6 significant digits would move a point at 10 m by up to 50 um.
TEST_F(IoTest, PlyRoundTripAscii) {
  const Cloud cloud = small_cloud();
  save_ply(path("a.ply"), cloud.view(), cloud.color_view(), false);
  expect_same_cloud(cloud, load_ply(path("a.ply")), 1e-6f, true);
  save_ply(path("a.ply"), cloud.view(), {}, false);
  expect_same_cloud(cloud, load_ply(path("a.ply")), 1e-6f, false);
}

TEST_F(IoTest, SavingIntoAMissingDirectoryThrows) {
  const Cloud cloud = small_cloud();
  EXPECT_THROW(save_pcd(path("no/such/dir/x.pcd"), cloud.view(), {}, true), std::exception);
  EXPECT_THROW(save_ply(path("no/such/dir/x.ply"), cloud.view(), {}, true), std::exception);
}

// ---- bad files -----------------------------------------------------------------

TEST_F(IoTest, MissingFileThrowsIosFailure) {
  EXPECT_THROW(load_pcd(path("missing.pcd")), std::ios_base::failure);
  EXPECT_THROW(load_ply(path("missing.ply")), std::ios_base::failure);
}

TEST_F(IoTest, EmptyFileThrowsInvalidArgument) {
  write_bytes("empty.pcd", "");
  write_bytes("empty.ply", "");
  EXPECT_THROW(load_pcd(path("empty.pcd")), InvalidArgument);
  EXPECT_THROW(load_ply(path("empty.ply")), InvalidArgument);
}

TEST_F(IoTest, GarbageFilesThrow) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(byte(rng));
  const std::string texts[] = {"hello world\n", noise, "ply\nformat nonsense\nend_header\n",
                               "# .PCD v0.7\nFIELDS x y z\nSIZE 4 4\n"};
  for (std::size_t k = 0; k < std::size(texts); ++k) {
    write_bytes("garbage.pcd", texts[k]);
    write_bytes("garbage.ply", texts[k]);
    EXPECT_THROW(load_pcd(path("garbage.pcd")), std::exception) << "text " << k;
    EXPECT_THROW(load_ply(path("garbage.ply")), std::exception) << "text " << k;
  }
}

TEST_F(IoTest, TruncatedBinaryPcdThrows) {
  const Cloud frame = small_frame();
  save_pcd(path("full.pcd"), frame.view(), frame.color_view(), true);
  const std::string bytes = read_bytes("full.pcd");
  write_bytes("half.pcd", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(load_pcd(path("half.pcd")), std::exception);
  // Cut just after the header: no data at all.
  write_bytes("header_only.pcd", bytes.substr(0, bytes.find("DATA binary") + 12));
  EXPECT_THROW(load_pcd(path("header_only.pcd")), std::exception);
}

TEST_F(IoTest, TruncatedBinaryPlyThrows) {
  const Cloud cloud = small_cloud();
  save_ply(path("full.ply"), cloud.view(), cloud.color_view(), true);
  const std::string bytes = read_bytes("full.ply");
  write_bytes("half.ply", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(load_ply(path("half.ply")), std::exception);
}

TEST_F(IoTest, HeaderClaimingMorePointsThanPresentThrows) {
  // ASCII: the header promises 100 points, the body has 3.
  write_bytes("ascii.pcd",
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              "WIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\nDATA ascii\n"
              "0 0 1\n0 1 1\n1 0 1\n");
  EXPECT_THROW(load_pcd(path("ascii.pcd")), std::exception);

  // Binary: a valid file whose header is edited to claim ten times its points.
  const Cloud cloud = small_cloud();
  save_pcd(path("valid.pcd"), cloud.view(), {}, true);
  std::string bytes = read_bytes("valid.pcd");
  const std::string n = std::to_string(cloud.size()), big = std::to_string(10 * cloud.size());
  for (const std::string key : {"WIDTH ", "POINTS "}) {
    const auto at = bytes.find(key + n);
    ASSERT_NE(at, std::string::npos) << key;
    bytes.replace(at, key.size() + n.size(), key + big);
  }
  write_bytes("claims_more.pcd", bytes);
  EXPECT_THROW(load_pcd(path("claims_more.pcd")), std::exception);
}

TEST_F(IoTest, FileWithoutXyzFieldsThrowsInvalidArgument) {
  write_bytes("no_xyz.pcd",
              "# .PCD v0.7\nVERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\n"
              "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1\n2\n");
  EXPECT_THROW(load_pcd(path("no_xyz.pcd")), InvalidArgument);
}

// ---- headers that lie about the data: refused before PCL reads or allocates ----

const char* const kXyzHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    "WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary_compressed\n";

std::string xyz_header(std::uint64_t n) {
  std::string header = kXyzHeader;
  for (std::size_t at; (at = header.find("{n}")) != std::string::npos;)
    header.replace(at, 3, std::to_string(n));
  return header;
}

// binary_compressed as PCL writes it: two uint32 sizes, then LZF, here of literal runs only
// (a control byte c < 32 followed by c + 1 bytes).
std::string compressed_body(const std::string& data, std::uint32_t declared_size) {
  std::string lzf;
  for (std::size_t i = 0; i < data.size(); i += 32) {
    const std::string run = data.substr(i, 32);
    lzf += static_cast<char>(run.size() - 1) + run;
  }
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(lzf.size()), declared_size};
  return std::string(reinterpret_cast<const char*>(sizes), sizeof sizes) + lzf;
}

TEST_F(IoTest, CompressedPcdReadsWhenItsSizesAgree) {
  std::string data(10 * 12, '\0');  // ten points at the origin, x x x ... y y y ... z z z
  write_bytes("ok.pcd", xyz_header(10) + compressed_body(data, 120));
  EXPECT_EQ(load_pcd(path("ok.pcd")).size(), 10u);
}

TEST_F(IoTest, CompressedPcdWhoseSizesDisagreeWithTheHeaderThrows) {
  const std::string ten(10 * 12, '\0');
  const std::string cases[] = {
      xyz_header(10) + std::string(8, '\0') + std::string(64, '\0'),  // both sizes 0
      xyz_header(1000000) + compressed_body(ten, 120),                // WIDTH 10^6, 10 points
      xyz_header(1000000) + compressed_body(ten, 12000000),           // and lies about it
      xyz_header(10) + compressed_body(ten, 0xFFFFFFF0u),             // 4 GB from 200 bytes
      xyz_header(10) + compressed_body(ten, 120).substr(0, 60),       // truncated LZF
  };
  for (std::size_t k = 0; k < std::size(cases); ++k) {
    write_bytes("lying.pcd", cases[k]);
    EXPECT_THROW(load_pcd(path("lying.pcd")), InvalidArgument) << "case " << k;
  }
}

TEST_F(IoTest, PlyWithAListAmongTheVertexPropertiesThrows) {
  // PCL's PLY reader would abort the process on an assertion.
  write_bytes("list.ply",
              "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
              "property float z\nproperty list uchar int ids\nend_header\n0 0 1 2 5 6\n");
  EXPECT_THROW(load_ply(path("list.ply")), InvalidArgument);
}

TEST_F(IoTest, WhatIsNoRegularFileThrowsWithoutReading) {
  fs::create_symlink("/dev/zero", dir / "zero.pcd");  // would read forever
  EXPECT_THROW(load_pcd(path("zero.pcd")), InvalidArgument);
  fs::create_directory(dir / "d.ply");
  EXPECT_THROW(load_ply(path("d.ply")), InvalidArgument);
}

TEST_F(IoTest, HeaderWithoutLineEndsThrowsAfter64KiB) {
  write_bytes("long.pcd", "# " + std::string(1 << 20, 'x'));
  EXPECT_THROW(load_pcd(path("long.pcd")), InvalidArgument);
}

TEST_F(IoTest, DoubleCoordinatesAndFloatPackedRgbAreRead) {
  // x y z as double and rgb as a float carrying 0x00RRGGBB, as some tools write them.
  struct Record {
    double x, y, z;
    float rgb;
  } __attribute__((packed));
  const Record records[2] = {{0.5, -1.25, 2.0, 0.0f}, {1.0, 2.0, 3.0, 0.0f}};
  std::string data(reinterpret_cast<const char*>(records), sizeof records);
  const std::uint32_t packed = (10u << 16) | (20u << 8) | 30u;
  std::memcpy(&data[sizeof(Record) + 24], &packed, 4);  // the second point's colour
  write_bytes("double.pcd",
              "VERSION 0.7\nFIELDS x y z rgb\nSIZE 8 8 8 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
              "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" +
                  data);
  const LoadedCloud loaded = load_pcd(path("double.pcd"));
  EXPECT_EQ(loaded.points, (std::vector<float>{0.5f, -1.25f, 2.0f, 1.0f, 2.0f, 3.0f}));
  EXPECT_EQ(loaded.colors, (std::vector<std::uint8_t>{0, 0, 0, 10, 20, 30}));
}

}  // namespace
}  // namespace affordpcl::synthetic
