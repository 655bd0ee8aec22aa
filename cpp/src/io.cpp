#include "affordpcl/io.h"

#include <filesystem>
#include <fstream>
#include <ios>
#include <map>
#include <sstream>

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "affordpcl/quiet_pcl.h"

namespace affordpcl {
namespace {

void require_readable(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw std::ios_base::failure("cannot open '" + path + "' for reading");
  if (stream.peek() == std::ifstream::traits_type::eof())
    throw InvalidArgument("'" + path + "' is empty");
}

bool has_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return pcl::getFieldIndex(blob, name) >= 0;
}

LoadedCloud from_blob(const pcl::PCLPointCloud2& blob, const std::string& path) {
  for (const char* axis : {"x", "y", "z"})
    require(has_field(blob, axis), "'" + path + "' has no '" + axis + "' field");
  require(blob.width * blob.height > 0, "'" + path + "' holds no points");
  require(blob.data.size() >= static_cast<std::size_t>(blob.row_step) * blob.height,
          "'" + path + "' is truncated: fewer data bytes than its header declares");

  LoadedCloud out;
  out.width = blob.width;
  out.height = blob.height;
  const bool colored = has_field(blob, "rgb") || has_field(blob, "rgba");
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  out.points.resize(3 * cloud.size());
  if (colored) out.colors.resize(3 * cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    out.points[3 * i] = p.x;
    out.points[3 * i + 1] = p.y;
    out.points[3 * i + 2] = p.z;
    if (colored) {
      out.colors[3 * i] = p.r;
      out.colors[3 * i + 1] = p.g;
      out.colors[3 * i + 2] = p.b;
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

/// The next `rows` non-empty lines of an ASCII body must each hold numbers only
/// (`columns` of them, unless columns is 0). PCL would read words as zeros and
/// stop silently at the end of a truncated file.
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
    require(columns == 0 || count == columns,
            "'" + path + "' is corrupt: a data row has " + std::to_string(count) +
                " values where the header declares " + std::to_string(columns));
    ++seen;
  }
  require(seen == rows, "'" + path + "' is truncated: " + std::to_string(seen) + " of " +
                            std::to_string(rows) + " data rows present");
}

void check_pcd_header(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::uint64_t header_bytes = 0;
  while (std::getline(stream, line)) {
    header_bytes += line.size() + 1;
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
    require(header_bytes < (1u << 16), "'" + path + "' is not a PCD file: header too long");
  }
  auto single = [&](const char* key) {
    require(header.count(key) && header[key].size() == 1,
            "'" + path + "' is not a valid PCD file: missing or bad " + key);
    return header[key][0];
  };
  auto number = [&](const std::string& text, const char* key) {
    require(!text.empty() && text.find_first_not_of("0123456789") == std::string::npos &&
                text.size() < 12,
            "'" + path + "' is not a valid PCD file: bad " + key);
    return std::stoull(text);
  };
  const std::string data = single("DATA");
  require(data == "ascii" || data == "binary" || data == "binary_compressed",
          "'" + path + "' is not a valid PCD file: unknown DATA '" + data + "'");
  const auto& fields = header["FIELDS"];
  require(!fields.empty() && header["SIZE"].size() == fields.size() &&
              header["TYPE"].size() == fields.size() &&
              (header["COUNT"].empty() || header["COUNT"].size() == fields.size()),
          "'" + path + "' is not a valid PCD file: FIELDS, SIZE, TYPE and COUNT disagree");
  std::uint64_t point_bytes = 0;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const auto size = number(header["SIZE"][f], "SIZE");
    const std::string& type = header["TYPE"][f];
    require((size == 1 || size == 2 || size == 4 || size == 8) &&
                (type == "F" || type == "I" || type == "U") && !(type == "F" && size < 4),
            "'" + path + "' is not a valid PCD file: bad SIZE/TYPE");
    const auto count = header["COUNT"].empty() ? 1 : number(header["COUNT"][f], "COUNT");
    require(count >= 1 && count <= 4096, "'" + path + "' is not a valid PCD file: bad COUNT");
    point_bytes += size * count;
  }
  const auto width = number(single("WIDTH"), "WIDTH");
  const auto height = header.count("HEIGHT") ? number(single("HEIGHT"), "HEIGHT") : 1;
  if (header.count("POINTS"))
    require(number(single("POINTS"), "POINTS") == width * height,
            "'" + path + "' is not a valid PCD file: POINTS differs from WIDTH * HEIGHT");
  require(width * height > 0, "'" + path + "' holds no points");
  if (data == "binary")
    require(file_size(path) >= header_bytes + width * height * point_bytes,
            "'" + path + "' is truncated: fewer data bytes than its header declares");
  if (data == "binary_compressed")
    require(file_size(path) >= header_bytes + 8,
            "'" + path + "' is truncated: no compressed data after the header");
  if (data == "ascii") {
    std::uint64_t columns = 0;
    for (std::size_t f = 0; f < fields.size(); ++f)
      columns += header["COUNT"].empty() ? 1 : number(header["COUNT"][f], "COUNT");
    check_ascii_body(stream, width * height, columns, path);
  }
}

void check_ply_header(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  std::string line;
  require(std::getline(stream, line) && line.rfind("ply", 0) == 0,
          "'" + path + "' is not a PLY file: it does not start with 'ply'");
  static const std::map<std::string, int> sizes = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},   {"uint8", 1},   {"short", 2},
      {"ushort", 2}, {"int16", 2}, {"uint16", 2}, {"int", 4},     {"uint", 4},
      {"int32", 4}, {"uint32", 4}, {"float", 4},  {"float32", 4}, {"double", 8},
      {"float64", 8}};
  std::string format, element;
  std::uint64_t header_bytes = line.size() + 1, vertices = 0, vertex_bytes = 0, vertex_columns = 0;
  int elements = 0, vertex_position = -1;  // vertex_position: which element holds the vertices
  bool ended = false, fixed_vertices = true;
  while (std::getline(stream, line)) {
    header_bytes += line.size() + 1;
    require(header_bytes < (1u << 16), "'" + path + "' is not a PLY file: header too long");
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
      require(!count.empty() && count.find_first_not_of("0123456789") == std::string::npos &&
                  count.size() < 12,
              "'" + path + "' is not a valid PLY file: bad element count");
      if (element == "vertex") {
        vertices = std::stoull(count);
        vertex_position = elements;
      }
      ++elements;
    } else if (key == "property" && element == "vertex") {
      std::string type;
      words >> type;
      if (type == "list") {
        fixed_vertices = false;
      } else {
        require(sizes.count(type), "'" + path + "' is not a valid PLY file: unknown type " + type);
        vertex_bytes += sizes.at(type);
        ++vertex_columns;
      }
    } else {
      require(key == "comment" || key == "obj_info" || key == "property" || key.empty(),
              "'" + path + "' is not a valid PLY file: unexpected header line");
    }
  }
  require(ended, "'" + path + "' is not a valid PLY file: no end_header");
  require(format == "ascii" || format == "binary_little_endian" || format == "binary_big_endian",
          "'" + path + "' is not a valid PLY file: unknown format");
  require(vertices > 0, "'" + path + "' holds no points");
  if (format != "ascii" && fixed_vertices)
    require(file_size(path) >= header_bytes + vertices * vertex_bytes,
            "'" + path + "' is truncated: fewer data bytes than its header declares");
  // In ASCII the vertex rows come first when the vertex element is declared first.
  if (format == "ascii" && vertex_position == 0)
    check_ascii_body(stream, vertices, fixed_vertices ? vertex_columns : 0, path);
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
