// PCD and PLY reading and writing: round trips, and bad files that must raise,
// never crash.
#include <gtest/gtest.h>

#include <cmath>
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

}  // namespace
}  // namespace affordpcl::synthetic
