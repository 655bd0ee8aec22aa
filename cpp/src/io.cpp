#include "affordpcl/io.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ios>
#include <limits>
#include <map>
#include <sstream>

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "affordpcl/quiet_pcl.h"

namespace affordpcl {
namespace {

// PCD and PLY headers are a few hundred bytes; 64 KiB without an end is no header.
constexpr std::uint64_t kMaxHeaderBytes = 1u << 16;

// PCL indexes points with 32-bit signed integers (pcl::index_t).
constexpr std::uint64_t kMaxPoints = std::numeric_limits<std::int32_t>::max();

void require_readable(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status))
    throw std::ios_base::failure("cannot open '" + path + "' for reading");
  // Opening a named pipe blocks until a writer comes, and a device such as
  // /dev/zero never ends: only regular files (or links to them) are clouds.
  require(std::filesystem::is_regular_file(status),
          "'" + path + "' is not a regular file (a directory, pipe or device is no cloud)");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw std::ios_base::failure("cannot open '" + path + "' for reading");
  if (stream.peek() == std::ifstream::traits_type::eof())
    throw InvalidArgument("'" + path + "' is empty");
}

/// The field `name` of a blob, or nullptr.
const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  const int index = pcl::getFieldIndex(blob, name);
  return index < 0 ? nullptr : &blob.fields[index];
}

/// A coordinate field as float (PCD files written by other tools may use double).
float coordinate(const std::uint8_t* at, std::uint8_t datatype) {
  if (datatype == pcl::PCLPointField::FLOAT64) {
    double value;
    std::memcpy(&value, at, sizeof value);
    return static_cast<float>(value);
  }
  float value;
  std::memcpy(&value, at, sizeof value);
  return value;
}

/// The points and colours of a parsed file, read field by field from PCL's blob.
/// pcl::fromPCLPointCloud2 would leave a field of another type than its point
/// type's (x as double, rgba as float) at zero with only a warning.
LoadedCloud from_blob(const pcl::PCLPointCloud2& blob, const std::string& path) {
  const pcl::PCLPointField* axes[3];
  for (int k = 0; k < 3; ++k) {
    const std::string axis(1, "xyz"[k]);
    axes[k] = find_field(blob, axis);
    require(axes[k] != nullptr, "'" + path + "' has no '" + axis + "' field");
    require((axes[k]->datatype == pcl::PCLPointField::FLOAT32 ||
             axes[k]->datatype == pcl::PCLPointField::FLOAT64) &&
                axes[k]->count == 1,
            "'" + path + "' has a field '" + axis + "' that is not one float or double");
  }
  // PCL packs colour into 32 bits, 0x00RRGGBB ('rgb', often typed as a float)
  // or 0xAARRGGBB ('rgba'); the bytes mean the same whatever TYPE says.
  const pcl::PCLPointField* colour = find_field(blob, "rgba");
  if (colour == nullptr) colour = find_field(blob, "rgb");
  if (colour != nullptr)
    require(pcl::getFieldSize(colour->datatype) == 4 && colour->count == 1,
            "'" + path + "' has a colour field '" + colour->name +
                "' that is not one packed 32-bit value");
  require(blob.width * blob.height > 0, "'" + path + "' holds no points");
  require(blob.data.size() >= static_cast<std::size_t>(blob.row_step) * blob.height,
          "'" + path + "' is truncated: fewer data bytes than its header declares");

  LoadedCloud out;
  out.width = blob.width;
  out.height = blob.height;
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  out.points.resize(3 * n);
  if (colour != nullptr) out.colors.resize(3 * n);
  std::size_t i = 0;
  for (std::size_t row = 0; row < blob.height; ++row) {
    for (std::size_t column = 0; column < blob.width; ++column, ++i) {
      const std::uint8_t* point = &blob.data[row * blob.row_step + column * blob.point_step];
      for (int k = 0; k < 3; ++k)
        out.points[3 * i + k] = coordinate(point + axes[k]->offset, axes[k]->datatype);
      if (colour != nullptr) {
        std::uint32_t packed;
        std::memcpy(&packed, point + colour->offset, sizeof packed);
        out.colors[3 * i] = static_cast<std::uint8_t>(packed >> 16);
        out.colors[3 * i + 1] = static_cast<std::uint8_t>(packed >> 8);
        out.colors[3 * i + 2] = static_cast<std::uint8_t>(packed);
      }
    }
  }
  return out;
}

// PCL's readers trust their input: garbage or a lying header can crash them.
// These checks read the header ourselves and refuse anything PCL might choke
// on, so that PCL only ever parses well-formed files.

std::uint64_t file_size(const std::string& path) { return std::filesystem::file_size(path); }

/// Text from a file, safe to put in a message: non-printable bytes become '?'.
std::string printable(const std::string& text) {
  std::string out = text.substr(0, 20);
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return out;
}

/// The next line of a header into `line`; `header_bytes` counts what was read.
/// Byte by byte, so that a file without line ends is refused after 64 KiB:
/// std::getline would first read the whole of it into memory.
bool header_line(std::istream& stream, std::string& line, std::uint64_t& header_bytes,
                 const std::string& path, const char* format) {
  line.clear();
  for (int c = stream.get(); c != std::char_traits<char>::eof(); c = stream.get()) {
    require(++header_bytes < kMaxHeaderBytes,
            "'" + path + "' is not a " + format + " file: header too long");
    if (c == '\n') return true;
    line.push_back(static_cast<char>(c));
  }
  return !line.empty();
}

/// The next `rows` non-empty lines of an ASCII body must each hold numbers only
/// (`columns` of them). PCL would read words as zeros and stop silently at the
/// end of a truncated file.
void check_ascii_body(std::istream& stream, std::uint64_t rows, std::uint64_t columns,
                      const std::string& path) {
  std::string line, token;
  std::uint64_t seen = 0;
  while (seen < rows && std::getline(stream, line)) {
    std::istringstream words(line);
    std::uint64_t count = 0;
    while (words >> token) {
      char* end = nullptr;
      std::strtod(token.c_str(), &end);
      require(end == token.c_str() + token.size(),
              "'" + path + "' is corrupt: '" + printable(token) + "' in its data is no number");
      ++count;
    }
    if (count == 0) continue;
    require(count == columns, "'" + path + "' is corrupt: a data row has " +
                                  std::to_string(count) + " values where the header declares " +
                                  std::to_string(columns));
    ++seen;
  }
  require(seen == rows, "'" + path + "' is truncated: " + std::to_string(seen) + " of " +
                            std::to_string(rows) + " data rows present");
}

/// A count from a header, refused when it is no number or more than PCL can index.
std::uint64_t header_count(const std::string& text, const std::string& what,
                           const std::string& path) {
  require(!text.empty() && text.find_first_not_of("0123456789") == std::string::npos &&
              text.size() < 12,
          "'" + path + "' is not a valid " + what + ": '" + printable(text) + "' is no count");
  const std::uint64_t count = std::stoull(text);
  require(count <= kMaxPoints, "'" + path + "' declares " + text + " in its " + what +
                                   ", more than PCL can index (2^31 - 1)");
  return count;
}

/// PCL reads binary_compressed data as two uint32 sizes, compressed and
/// uncompressed, then LZF data. It allocates the uncompressed size (twice)
/// before decompressing and copies WIDTH x HEIGHT points out of it whatever
/// it holds, so both sizes must agree with the header and the file.
void check_compressed_sizes(std::istream& stream, std::uint64_t header_bytes,
                            std::uint64_t cloud_bytes, const std::string& path) {
  std::uint32_t sizes[2] = {0, 0};
  stream.read(reinterpret_cast<char*>(sizes), sizeof sizes);
  require(stream.gcount() == sizeof sizes,
          "'" + path + "' is truncated: no compressed data after the header");
  const std::uint64_t compressed = sizes[0], uncompressed = sizes[1];
  require(uncompressed == cloud_bytes,
          "'" + path + "' is corrupt: its compressed data declares " +
              std::to_string(uncompressed) + " bytes where WIDTH x HEIGHT points need " +
              std::to_string(cloud_bytes));
  require(compressed > 0 && header_bytes + sizeof sizes + compressed <= file_size(path),
          "'" + path + "' is truncated: it declares " + std::to_string(compressed) +
              " compressed bytes and holds " +
              std::to_string(file_size(path) - header_bytes - sizeof sizes));
  // An LZF back-reference of 3 bytes copies at most 264, so no LZF stream
  // unpacks to more than 88 times its size: a larger claim is a lie.
  require(uncompressed <= 88 * compressed,
          "'" + path + "' is corrupt: " + std::to_string(compressed) +
              " compressed bytes cannot unpack to " + std::to_string(uncompressed));
}

void check_pcd_header(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::uint64_t header_bytes = 0;
  while (header_line(stream, line, header_bytes, path, "PCD")) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key, word;
    words >> key;
    require(key == "VERSION" || key == "FIELDS" || key == "SIZE" || key == "TYPE" ||
                key == "COUNT" || key == "WIDTH" || key == "HEIGHT" || key == "VIEWPOINT" ||
                key == "POINTS" || key == "DATA",
            "'" + path + "' is not a PCD file: unexpected header line");
    while (words >> word) header[key].push_back(word);
    if (key == "DATA") break;
  }
  auto single = [&](const char* key) {
    require(header.count(key) && header[key].size() == 1,
            "'" + path + "' is not a valid PCD file: missing or bad " + key);
    return header[key][0];
  };
  auto number = [&](const std::string& text, const char* key) {
    return header_count(text, std::string("PCD file's ") + key, path);
  };
  const std::string data = single("DATA");
  require(data == "ascii" || data == "binary" || data == "binary_compressed",
          "'" + path + "' is not a valid PCD file: unknown DATA '" + printable(data) + "'");
  const auto& fields = header["FIELDS"];
  require(!fields.empty() && header["SIZE"].size() == fields.size() &&
              header["TYPE"].size() == fields.size() &&
              (header["COUNT"].empty() || header["COUNT"].size() == fields.size()),
          "'" + path + "' is not a valid PCD file: FIELDS, SIZE, TYPE and COUNT disagree");
  std::uint64_t point_bytes = 0, columns = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const auto size = number(header["SIZE"][f], "SIZE");
    const std::string& type = header["TYPE"][f];
    require((size == 1 || size == 2 || size == 4 || size == 8) &&
                (type == "F" || type == "I" || type == "U") && !(type == "F" && size < 4),
            "'" + path + "' is not a valid PCD file: bad SIZE/TYPE");
    const auto count = header["COUNT"].empty() ? 1 : number(header["COUNT"][f], "COUNT");
    require(count >= 1 && count <= 4096, "'" + path + "' is not a valid PCD file: bad COUNT");
    point_bytes += size * count;
    columns += count;
  }
  const auto width = number(single("WIDTH"), "WIDTH");
  const auto height = header.count("HEIGHT") ? number(single("HEIGHT"), "HEIGHT") : 1;
  const auto points = width * height;  // < 2^62: no overflow
  require(points <= kMaxPoints, "'" + path + "' declares " + std::to_string(points) +
                                    " points, more than PCL can index (2^31 - 1)");
  if (header.count("POINTS"))
    require(number(single("POINTS"), "POINTS") == points,
            "'" + path + "' is not a valid PCD file: POINTS differs from WIDTH * HEIGHT");
  require(points > 0, "'" + path + "' holds no points");
  if (data == "binary")
    require(file_size(path) >= header_bytes + points * point_bytes,
            "'" + path + "' is truncated: fewer data bytes than its header declares");
  if (data == "binary_compressed")
    check_compressed_sizes(stream, header_bytes, points * point_bytes, path);
  if (data == "ascii") check_ascii_body(stream, points, columns, path);
}

void check_ply_header(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  std::string line;
  std::uint64_t header_bytes = 0;
  require(header_line(stream, line, header_bytes, path, "PLY") && line.rfind("ply", 0) == 0,
          "'" + path + "' is not a PLY file: it does not start with 'ply'");
  static const std::map<std::string, int> sizes = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},   {"uint8", 1},   {"short", 2},
      {"ushort", 2}, {"int16", 2}, {"uint16", 2}, {"int", 4},     {"uint", 4},
      {"int32", 4}, {"uint32", 4}, {"float", 4},  {"float32", 4}, {"double", 8},
      {"float64", 8}};
  std::string format, element;
  std::uint64_t vertices = 0, vertex_bytes = 0, vertex_columns = 0;
  int elements = 0, vertex_position = -1;  // vertex_position: which element holds the vertices
  bool ended = false;
  while (header_line(stream, line, header_bytes, path, "PLY")) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      words >> format;
    } else if (key == "element") {
      std::string count;
      words >> element >> count;
      const auto n = header_count(count, "PLY file's element count", path);
      if (element == "vertex") {
        vertices = n;
        vertex_position = elements;
      }
      ++elements;
    } else if (key == "property" && element == "vertex") {
      std::string type, name;
      words >> type;
      if (type == "list") words >> name >> name;  // the count's and the items' types
      words >> name;
      // PCL's PLY reader asserts (aborting the process) on a list among the
      // vertex properties.
      require(type != "list", "'" + path + "' has a list property '" + printable(name) +
                                  "' in its vertex element, which PCL cannot read");
      require(sizes.count(type),
              "'" + path + "' is not a valid PLY file: unknown type " + printable(type));
      vertex_bytes += sizes.at(type);
      ++vertex_columns;
    } else {
      require(key == "comment" || key == "obj_info" || key == "property" || key.empty(),
              "'" + path + "' is not a valid PLY file: unexpected header line");
    }
  }
  require(ended, "'" + path + "' is not a valid PLY file: no end_header");
  require(format == "ascii" || format == "binary_little_endian" || format == "binary_big_endian",
          "'" + path + "' is not a valid PLY file: unknown format");
  require(vertices > 0, "'" + path + "' holds no points");
  if (format != "ascii")
    require(file_size(path) >= header_bytes + vertices * vertex_bytes,
            "'" + path + "' is truncated: fewer data bytes than its header declares");
  // In ASCII the vertex rows come first when the vertex element is declared first.
  if (format == "ascii" && vertex_position == 0)
    check_ascii_body(stream, vertices, vertex_columns, path);
}

}  // namespace

LoadedCloud load_pcd(const std::string& path) {
  require_readable(path);
  check_pcd_header(path);
  QuietPcl quiet;
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(path, blob) < 0)
    throw InvalidArgument("'" + path + "' is not a valid PCD file (header or data corrupt)");
  return from_blob(blob, path);
}

LoadedCloud load_ply(const std::string& path) {
  require_readable(path);
  check_ply_header(path);
  QuietPcl quiet;
  pcl::PCLPointCloud2 blob;
  pcl::PLYReader reader;
  if (reader.read(path, blob) < 0)
    throw InvalidArgument("'" + path + "' is not a valid PLY file (header or data corrupt)");
  return from_blob(blob, path);
}

namespace {

template <typename Writer>
void write_cloud(Writer&& write, const std::string& path, const PointsView& points,
                 const ColorsView& colors) {
  int status;
  if (colors.empty()) {
    status = write(*to_pcl_xyz(points));
  } else {
    status = write(*to_pcl_xyzrgba(points, colors));
  }
  if (status < 0) throw std::ios_base::failure("cannot write '" + path + "'");
}

}  // namespace

void save_pcd(const std::string& path, const PointsView& points, const ColorsView& colors,
              bool binary) {
  QuietPcl quiet;
  pcl::PCDWriter writer;
  write_cloud([&](const auto& cloud) { return writer.write(path, cloud, binary); }, path, points,
              colors);
}

void save_ply(const std::string& path, const PointsView& points, const ColorsView& colors,
              bool binary) {
  QuietPcl quiet;
  pcl::PLYWriter writer;
  // use_camera=true: PCL 1.13's ASCII writer keeps full float precision only on
  // that path (without the camera element it formats vertices at 6 digits).
  write_cloud([&](const auto& cloud) { return writer.write(path, cloud, binary, true); }, path,
              points, colors);
}

}  // namespace affordpcl
