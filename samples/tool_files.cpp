// SPDX-License-Identifier: BSD-3-Clause
// The tools' file handling: inputs checked (io::checkInputFile, io::checkDeclaredSize: a regular,
// readable file whose header does not promise more than it holds), outputs checked before any work (a
// writable directory, not an input), and every write through a temporary file beside the output,
// checked to the last byte and renamed.
#include "tool_common.h"

#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace pcl_ppss {
namespace tools {

namespace {

std::string
directoryOf (const std::string& path)
{
  const auto slash = path.find_last_of ('/');
  if (slash == std::string::npos)
    return ".";
  return slash == 0 ? "/" : path.substr (0, slash);
}

} // namespace

bool
checkInputFile (const std::string& path, std::size_t* size)
{
  std::string error;
  return printedIfFailed (io::checkInputFile (path, error, size), error);
}

bool
checkDeclaredSize (const std::string& path)
{
  std::string error;
  return printedIfFailed (io::checkDeclaredSize (path, error), error);
}

bool
checkOutputPaths (const std::vector<std::string>& outputs, const std::vector<std::string>& inputs)
{
  struct stat st, other;
  for (std::size_t i = 0; i < outputs.size (); ++i)
  {
    const std::string& out = outputs[i];
    const std::string dir = directoryOf (out);
    if (::stat (dir.c_str (), &st) != 0 || !S_ISDIR (st.st_mode))
    {
      pcl::console::print_error ("%s: cannot write there: %s is not a directory.\n", out.c_str (), dir.c_str ());
      return false;
    }
    if (::access (dir.c_str (), W_OK | X_OK) != 0)
    {
      pcl::console::print_error ("%s: cannot write there: the directory %s is not writable.\n", out.c_str (),
                                 dir.c_str ());
      return false;
    }
    if (::stat (out.c_str (), &st) != 0)
    {
      for (std::size_t j = 0; j < i; ++j)
        if (outputs[j] == out)
        {
          pcl::console::print_error ("%s: given as two outputs; give each output its own file.\n", out.c_str ());
          return false;
        }
      continue;
    }
    if (S_ISDIR (st.st_mode))
    {
      pcl::console::print_error ("%s: is a directory; give the output a file name.\n", out.c_str ());
      return false;
    }
    for (const auto& in : inputs)
      if (::stat (in.c_str (), &other) == 0 && other.st_dev == st.st_dev && other.st_ino == st.st_ino)
      {
        pcl::console::print_error ("%s: is also the input %s; write to another file (the input would be replaced).\n",
                                   out.c_str (), in.c_str ());
        return false;
      }
    for (std::size_t j = 0; j < i; ++j)
      if (::stat (outputs[j].c_str (), &other) == 0 && other.st_dev == st.st_dev && other.st_ino == st.st_ino)
      {
        pcl::console::print_error ("%s: given as two outputs; give each output its own file.\n", out.c_str ());
        return false;
      }
  }
  return true;
}

bool
readFileBytes (const std::string& path, std::vector<std::uint8_t>& bytes)
{
  bytes.clear ();
  std::size_t size = 0;
  if (!checkInputFile (path, &size))
    return false;
  std::FILE* file = std::fopen (path.c_str (), "rb");
  if (!file)
  {
    pcl::console::print_error ("%s: cannot open the file (%s).\n", path.c_str (), std::strerror (errno));
    return false;
  }
  // At most the size the file had when checked: a file that grows meanwhile is read no further.
  bytes.resize (size);
  const std::size_t got = size > 0 ? std::fread (bytes.data (), 1, size, file) : 0;
  const bool failed = std::ferror (file) != 0;
  std::fclose (file);
  bytes.resize (got);
  if (failed)
  {
    pcl::console::print_error ("%s: cannot read the file.\n", path.c_str ());
    return false;
  }
  return true;
}

// ---- Writing -------------------------------------------------------------------------------------

namespace {

/** \brief The fields of \a cloud in the order of their offsets. */
std::vector<pcl::PCLPointField>
fieldsByOffset (const pcl::PCLPointCloud2& cloud)
{
  std::vector<pcl::PCLPointField> fields = cloud.fields;
  std::sort (fields.begin (), fields.end (),
             [] (const pcl::PCLPointField& a, const pcl::PCLPointField& b) { return a.offset < b.offset; });
  return fields;
}

std::size_t
fieldBytes (const pcl::PCLPointField& f)
{
  return static_cast<std::size_t> (pcl::getFieldSize (f.datatype)) * std::max<std::uint32_t> (f.count, 1);
}

std::string
pcdHeader (const pcl::PCLPointCloud2& cloud, const std::vector<pcl::PCLPointField>& fields)
{
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : fields)
    h << ' ' << f.name;
  h << "\nSIZE";
  for (const auto& f : fields)
    h << ' ' << pcl::getFieldSize (f.datatype);
  h << "\nTYPE";
  for (const auto& f : fields)
    h << ' ' << pcl::getFieldType (f.datatype);
  h << "\nCOUNT";
  for (const auto& f : fields)
    h << ' ' << std::max<std::uint32_t> (f.count, 1);
  h << "\nWIDTH " << cloud.width << "\nHEIGHT " << cloud.height << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
    << static_cast<std::size_t> (cloud.width) * cloud.height << "\nDATA binary\n";
  return h.str ();
}

const char*
plyTypeName (std::uint8_t datatype)
{
  switch (datatype)
  {
  case pcl::PCLPointField::INT8:
    return "char";
  case pcl::PCLPointField::UINT8:
    return "uchar";
  case pcl::PCLPointField::INT16:
    return "short";
  case pcl::PCLPointField::UINT16:
    return "ushort";
  case pcl::PCLPointField::INT32:
    return "int";
  case pcl::PCLPointField::UINT32:
    return "uint";
  case pcl::PCLPointField::FLOAT64:
    return "double";
  default:
    return "float";
  }
}

bool
isColorField (const pcl::PCLPointField& f)
{
  return (f.name == "rgb" || f.name == "rgba") && pcl::getFieldSize (f.datatype) == 4;
}

std::string
plyHeader (const pcl::PCLPointCloud2& cloud, const std::vector<pcl::PCLPointField>& fields)
{
  const std::uint16_t probe = 1;
  const bool little = *reinterpret_cast<const std::uint8_t*> (&probe) == 1;
  std::ostringstream h;
  h << "ply\nformat " << (little ? "binary_little_endian" : "binary_big_endian") << " 1.0\nelement vertex "
    << static_cast<std::size_t> (cloud.width) * cloud.height << '\n';
  for (const auto& f : fields)
  {
    if (isColorField (f)) // PCL's convention: packed 0xAARRGGBB as uchar red, green, blue (alpha)
    {
      h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
      if (f.name == "rgba")
        h << "property uchar alpha\n";
      continue;
    }
    // PLY's names of the normal (PCL's reader maps them back to normal_x, normal_y, normal_z).
    const std::string name = f.name == "normal_x"   ? "nx"
                             : f.name == "normal_y" ? "ny"
                             : f.name == "normal_z" ? "nz"
                                                    : f.name;
    for (std::uint32_t k = 0; k < std::max<std::uint32_t> (f.count, 1); ++k)
      h << "property " << plyTypeName (f.datatype) << ' ' << name << (f.count > 1 ? std::to_string (k) : "") << '\n';
  }
  h << "end_header\n";
  return h.str ();
}

/** \brief The records of \a cloud, packed (no padding), colour fields as PLY's uchar channels when
 * \a ply, written through \a file in blocks. */
bool
writeRecords (std::FILE* file, const pcl::PCLPointCloud2& cloud, const std::vector<pcl::PCLPointField>& fields,
              bool ply)
{
  const std::size_t points = static_cast<std::size_t> (cloud.width) * cloud.height;
  std::vector<std::uint8_t> block;
  block.reserve (1 << 20);
  for (std::size_t i = 0; i < points; ++i)
  {
    const std::uint8_t* record = cloud.data.data () + i * cloud.point_step;
    for (const auto& f : fields)
    {
      if (ply && isColorField (f))
      {
        std::uint32_t packed = 0;
        std::memcpy (&packed, record + f.offset, 4);
        for (const int shift : {16, 8, 0})
          block.push_back (static_cast<std::uint8_t> (packed >> shift));
        if (f.name == "rgba")
          block.push_back (static_cast<std::uint8_t> (packed >> 24));
        continue;
      }
      block.insert (block.end (), record + f.offset, record + f.offset + fieldBytes (f));
    }
    if (block.size () >= (1u << 20) || i + 1 == points)
    {
      if (std::fwrite (block.data (), 1, block.size (), file) != block.size ())
        return false;
      block.clear ();
    }
  }
  return true;
}

} // namespace

struct OutputFiles::Pending
{
  std::string path, temporary;
};

OutputFiles::OutputFiles () = default;

OutputFiles::~OutputFiles ()
{
  for (const auto& p : pending_)
    std::remove (p.temporary.c_str ());
}

bool
OutputFiles::add (const std::string& path, const std::function<bool (std::FILE*)>& write)
{
  const auto slash = path.find_last_of ('/');
  const std::string name = slash == std::string::npos ? path : path.substr (slash + 1);
  // Same directory, so that rename() is atomic.
  const std::string temporary =
    directoryOf (path) + "/." + name + ".tmp" + std::to_string (::getpid ()) + "_" + std::to_string (pending_.size ());
  std::FILE* file = std::fopen (temporary.c_str (), "wb");
  if (!file)
  {
    pcl::console::print_error ("%s: cannot write the file (%s).\n", path.c_str (), std::strerror (errno));
    return false;
  }
  pending_.push_back ({path, temporary});
  // The first failure's errno names the cause (ENOSPC, EFBIG, EIO...).
  int error = 0;
  const auto check = [&error] (bool step_ok) {
    if (!step_ok && error == 0)
      error = errno != 0 ? errno : EIO;
    return step_ok;
  };
  errno = 0;
  bool ok = check (write (file));
  ok = check (std::fflush (file) == 0) && ok;
  ok = check (::fsync (::fileno (file)) == 0) && ok;
  ok = check (std::fclose (file) == 0) && ok;
  if (!ok)
  {
    pcl::console::print_error ("%s: cannot write the file (%s); nothing was written.\n", path.c_str (),
                               std::strerror (error));
    return false;
  }
  return true;
}

bool
OutputFiles::addCloud (const std::string& path, const pcl::PCLPointCloud2& cloud)
{
  const std::string ext = extensionOf (path);
  if (ext != ".pcd" && ext != ".ply")
  {
    pcl::console::print_error ("%s: unsupported output type (expected .pcd or .ply).\n", path.c_str ());
    return false;
  }
  return add (path, [&] (std::FILE* file) {
    const auto fields = fieldsByOffset (cloud);
    const std::string header = ext == ".pcd" ? pcdHeader (cloud, fields) : plyHeader (cloud, fields);
    return std::fwrite (header.data (), 1, header.size (), file) == header.size () &&
           writeRecords (file, cloud, fields, ext == ".ply");
  });
}

bool
OutputFiles::addBytes (const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  return add (path, [&] (std::FILE* file) {
    return bytes.empty () || std::fwrite (bytes.data (), 1, bytes.size (), file) == bytes.size ();
  });
}

bool
OutputFiles::commit ()
{
  for (std::size_t i = 0; i < pending_.size (); ++i)
    if (std::rename (pending_[i].temporary.c_str (), pending_[i].path.c_str ()) != 0)
    {
      pcl::console::print_error ("%s: cannot write the file (%s).\n", pending_[i].path.c_str (), std::strerror (errno));
      pending_.erase (pending_.begin (), pending_.begin () + static_cast<std::ptrdiff_t> (i));
      return false;
    }
  pending_.clear ();
  return true;
}

bool
saveCloudAtomically (const std::string& path, const pcl::PCLPointCloud2& cloud)
{
  OutputFiles out;
  return out.addCloud (path, cloud) && out.commit ();
}

template <typename PointT>
bool
saveCloudAtomically (const std::string& path, const pcl::PointCloud<PointT>& cloud)
{
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2 (cloud, blob);
  return saveCloudAtomically (path, blob);
}

bool
saveBytesAtomically (const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  OutputFiles out;
  return out.addBytes (path, bytes) && out.commit ();
}

template bool saveCloudAtomically<pcl::PointXYZ> (const std::string&, const pcl::PointCloud<pcl::PointXYZ>&);
template bool saveCloudAtomically<pcl::PointNormal> (const std::string&, const pcl::PointCloud<pcl::PointNormal>&);
template bool saveCloudAtomically<pcl::PointXYZRGB> (const std::string&, const pcl::PointCloud<pcl::PointXYZRGB>&);
template bool saveCloudAtomically<pcl::PointXYZRGBNormal> (const std::string&,
                                                           const pcl::PointCloud<pcl::PointXYZRGBNormal>&);

} // namespace tools
} // namespace pcl_ppss
