#include "trolley_map_server/map_loader.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

namespace trolley
{

namespace
{

constexpr std::size_t kMaxPixels = std::size_t{ 1 } << 28;  // 268 M cells: far beyond any real map

std::string num(double v)
{
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string describe(const YAML::Node& node)
{
  if (!node.IsDefined() || node.IsNull())
    return "nothing";
  if (node.IsScalar())
    return "'" + node.Scalar() + "'";
  if (node.IsSequence())
    return "a list of " + std::to_string(node.size());
  return "a mapping";
}

double requireNumber(const YAML::Node& root, const std::string& file, const char* key)
{
  const YAML::Node node = root[key];
  if (!node.IsDefined() || node.IsNull())
    throw MapLoadError(file, key, "missing (required)");
  double v = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v))
    throw MapLoadError(file, key, "must be a number, got " + describe(node));
  return v;
}

/// Netpbm header tokens: whitespace separated, '#' comments up to the end of the line.
struct PnmCursor
{
  PnmCursor(const std::string& d, const std::string& p) : data(d), path(p) {}

  void skipSpaceAndComments()
  {
    while (pos < data.size())
    {
      const char c = data[pos];
      if (c == '#')
      {
        while (pos < data.size() && data[pos] != '\n' && data[pos] != '\r')
          ++pos;
      }
      else if (std::isspace(static_cast<unsigned char>(c)))
        ++pos;
      else
        break;
    }
  }

  /// Reads an unsigned decimal integer; `what` names it in the error.
  unsigned long readUnsigned(const char* what)
  {
    skipSpaceAndComments();
    const std::size_t start = pos;
    unsigned long v = 0;
    while (pos < data.size() && std::isdigit(static_cast<unsigned char>(data[pos])))
    {
      v = v * 10 + static_cast<unsigned long>(data[pos] - '0');
      if (v > std::numeric_limits<uint32_t>::max())
        fail(std::string(what) + " is too large");
      ++pos;
    }
    if (pos == start)
      fail(std::string("expected ") + what +
           (pos >= data.size() ? ", got end of file" : ", got '" + std::string(1, data[pos]) + "'"));
    return v;
  }

  [[noreturn]] void fail(const std::string& reason) const { throw MapLoadError(path, "image", reason); }

  const std::string& data;
  const std::string& path;
  std::size_t pos{ 0 };
};

std::string readWholeFile(const std::string& path, const std::string& field)
{
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw MapLoadError(path, field, "file does not exist");
  if (std::filesystem::is_directory(path, ec))
    throw MapLoadError(path, field, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw MapLoadError(path, field, std::string("cannot be opened: ") + std::strerror(errno));
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    throw MapLoadError(path, field, "read error");
  return data;
}

}  // namespace

MapLoadError::MapLoadError(const std::string& file, const std::string& field, const std::string& reason)
  : std::runtime_error(file + ": field '" + field + "': " + reason)
  , file_(file)
  , field_(field)
  , reason_(reason)
{
}

bool parseMapMode(const std::string& name, MapMode& mode)
{
  if (name == "trinary")
    mode = MapMode::kTrinary;
  else if (name == "scale")
    mode = MapMode::kScale;
  else if (name == "raw")
    mode = MapMode::kRaw;
  else
    return false;
  return true;
}

void MapMetadata::validate(const std::string& file) const
{
  if (image.empty())
    throw MapLoadError(file, "image", "must name an image file");
  if (!std::isfinite(resolution) || resolution <= 0.0)
    throw MapLoadError(file, "resolution", "must be a number > 0, got " + num(resolution));
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y) || !std::isfinite(origin_yaw))
    throw MapLoadError(file, "origin", "must hold finite numbers [x, y, yaw]");
  if (!std::isfinite(occupied_thresh) || occupied_thresh < 0.0 || occupied_thresh > 1.0)
    throw MapLoadError(file, "occupied_thresh", "must be in [0, 1], got " + num(occupied_thresh));
  if (!std::isfinite(free_thresh) || free_thresh < 0.0 || free_thresh > 1.0)
    throw MapLoadError(file, "free_thresh", "must be in [0, 1], got " + num(free_thresh));
  if (!(free_thresh < occupied_thresh))
    throw MapLoadError(file, "free_thresh",
                       "must be below occupied_thresh (" + num(free_thresh) + " >= " + num(occupied_thresh) + ")");
}

MapMetadata loadMapMetadata(const std::string& yaml_path)
{
  const std::string text = readWholeFile(yaml_path, "yaml");
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw MapLoadError(yaml_path, "yaml",
                       "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                           std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap())
    throw MapLoadError(yaml_path, "yaml", "must be a mapping of map_server fields, got " + describe(root));

  MapMetadata m;
  // image
  const YAML::Node image = root["image"];
  if (!image.IsDefined() || image.IsNull())
    throw MapLoadError(yaml_path, "image", "missing (required)");
  if (!image.IsScalar() || image.Scalar().empty())
    throw MapLoadError(yaml_path, "image", "must be a file name, got " + describe(image));
  std::filesystem::path img(image.Scalar());
  if (img.is_relative())
    img = std::filesystem::path(yaml_path).parent_path() / img;
  m.image = img.lexically_normal().string();

  m.resolution = requireNumber(root, yaml_path, "resolution");

  const YAML::Node origin = root["origin"];
  if (!origin.IsDefined() || origin.IsNull())
    throw MapLoadError(yaml_path, "origin", "missing (required)");
  if (!origin.IsSequence() || origin.size() != 3)
    throw MapLoadError(yaml_path, "origin", "must be a list [x, y, yaw], got " + describe(origin));
  double o[3];
  for (std::size_t i = 0; i < 3; ++i)
    if (!origin[i].IsScalar() || !YAML::convert<double>::decode(origin[i], o[i]))
      throw MapLoadError(yaml_path, "origin",
                         "element " + std::to_string(i) + " is not a number: " + describe(origin[i]));
  m.origin_x = o[0];
  m.origin_y = o[1];
  m.origin_yaw = o[2];

  m.occupied_thresh = requireNumber(root, yaml_path, "occupied_thresh");
  m.free_thresh = requireNumber(root, yaml_path, "free_thresh");

  const YAML::Node negate = root["negate"];
  if (negate.IsDefined() && !negate.IsNull())
  {
    int as_int = 0;
    bool as_bool = false;
    if (negate.IsScalar() && YAML::convert<int>::decode(negate, as_int) && (as_int == 0 || as_int == 1))
      m.negate = as_int == 1;
    else if (negate.IsScalar() && YAML::convert<bool>::decode(negate, as_bool))
      m.negate = as_bool;
    else
      throw MapLoadError(yaml_path, "negate", "must be 0, 1, false or true, got " + describe(negate));
  }

  const YAML::Node mode = root["mode"];
  if (mode.IsDefined() && !mode.IsNull())
  {
    if (!mode.IsScalar() || !parseMapMode(mode.Scalar(), m.mode))
      throw MapLoadError(yaml_path, "mode", "unknown mode " + describe(mode) + " (expected trinary, scale or raw)");
  }

  m.validate(yaml_path);
  return m;
}

GrayImage loadGrayImage(const std::string& image_path)
{
  const std::string data = readWholeFile(image_path, "image");
  PnmCursor r(data, image_path);
  if (data.size() < 2 || data[0] != 'P' || (data[1] != '2' && data[1] != '3' && data[1] != '5' && data[1] != '6'))
    r.fail("not a PGM/PPM image (expected magic P2, P3, P5 or P6; PNG and other formats are not supported)");
  const char kind = data[1];
  const bool binary = kind == '5' || kind == '6';
  const int channels = (kind == '3' || kind == '6') ? 3 : 1;
  r.pos = 2;
  if (r.pos < data.size() && !std::isspace(static_cast<unsigned char>(data[r.pos])) && data[r.pos] != '#')
    r.fail("malformed header after the magic number");
  const unsigned long width = r.readUnsigned("the width");
  const unsigned long height = r.readUnsigned("the height");
  const unsigned long maxval = r.readUnsigned("the maximum gray value");
  if (width == 0 || height == 0)
    r.fail("empty image (" + std::to_string(width) + " x " + std::to_string(height) + ")");
  if (width * height > kMaxPixels)
    r.fail("image too large (" + std::to_string(width) + " x " + std::to_string(height) + ")");
  if (maxval == 0 || maxval > 65535)
    r.fail("maximum gray value must be in 1..65535, got " + std::to_string(maxval));

  GrayImage img;
  img.width = static_cast<int>(width);
  img.height = static_cast<int>(height);
  const std::size_t n = static_cast<std::size_t>(width) * height;
  img.pixels.resize(n);
  const double scale = 255.0 / static_cast<double>(maxval);
  const std::size_t samples = n * static_cast<std::size_t>(channels);

  auto store = [&](std::size_t pixel, double sum) {
    // Gray = mean of the channels (map_server averages RGB), scaled to 0..255.
    img.pixels[pixel] = static_cast<float>(sum / channels * scale);
  };

  if (binary)
  {
    // Exactly one whitespace byte separates maxval from the raster.
    if (r.pos >= data.size() || !std::isspace(static_cast<unsigned char>(data[r.pos])))
      r.fail("missing whitespace before the pixel data");
    ++r.pos;
    const std::size_t bytes_per_sample = maxval > 255 ? 2 : 1;
    const std::size_t need = samples * bytes_per_sample;
    const std::size_t have = data.size() - r.pos;
    if (have < need)
      r.fail("truncated pixel data: expected " + std::to_string(need) + " bytes, got " + std::to_string(have));
    const auto* p = reinterpret_cast<const unsigned char*>(data.data() + r.pos);
    for (std::size_t i = 0; i < n; ++i)
    {
      double sum = 0.0;
      for (int c = 0; c < channels; ++c)
      {
        unsigned v = bytes_per_sample == 2 ? (static_cast<unsigned>(p[0]) << 8) | p[1] : p[0];
        p += bytes_per_sample;
        if (v > maxval)
          r.fail("pixel value " + std::to_string(v) + " exceeds the maximum " + std::to_string(maxval));
        sum += v;
      }
      store(i, sum);
    }
  }
  else
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      double sum = 0.0;
      for (int c = 0; c < channels; ++c)
      {
        const unsigned long v = r.readUnsigned("a pixel value");
        if (v > maxval)
          r.fail("pixel value " + std::to_string(v) + " exceeds the maximum " + std::to_string(maxval));
        sum += static_cast<double>(v);
      }
      store(i, sum);
    }
  }
  return img;
}

Grid imageToGrid(const GrayImage& image, const MapMetadata& meta)
{
  Grid g;
  g.width = image.width;
  g.height = image.height;
  g.resolution = meta.resolution;
  g.origin_x = meta.origin_x;
  g.origin_y = meta.origin_y;
  g.origin_yaw = meta.origin_yaw;
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, -1);
  for (int row = 0; row < image.height; ++row)
  {
    // Image row 0 is the top of the map; grid row 0 is the bottom (at the origin).
    const std::size_t out_row = static_cast<std::size_t>(image.height - 1 - row) * g.width;
    for (int col = 0; col < image.width; ++col)
    {
      double gray = image.at(col, row);
      if (meta.negate)
        gray = 255.0 - gray;
      int8_t value = -1;
      if (meta.mode == MapMode::kRaw)
      {
        // map_server stores the raw byte in the int8 cell (values above 127 wrap around).
        value = static_cast<int8_t>(static_cast<uint8_t>(static_cast<int>(gray)));
      }
      else
      {
        const double occ = (255.0 - gray) / 255.0;
        if (occ > meta.occupied_thresh)
          value = 100;
        else if (occ < meta.free_thresh)
          value = 0;
        else if (meta.mode == MapMode::kTrinary)
          value = -1;
        else
        {
          const double ratio = (occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh);
          value = static_cast<int8_t>(1 + static_cast<int>(98.0 * ratio));
        }
      }
      g.data[out_row + col] = value;
    }
  }
  return g;
}

Grid loadMap(const std::string& yaml_path)
{
  const MapMetadata meta = loadMapMetadata(yaml_path);
  GrayImage image;
  try
  {
    image = loadGrayImage(meta.image);
  }
  catch (const MapLoadError& e)
  {
    // Name both the YAML file and its 'image' field, and the image's own problem.
    throw MapLoadError(yaml_path, "image", e.file() + ": " + e.reason());
  }
  return imageToGrid(image, meta);
}

}  // namespace trolley
