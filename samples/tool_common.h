// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file tool_common.h
 * \brief What every command-line tool shares: loading (the io layer's guarded reader, its errors
 * printed), atomic saving, option parsing, progress.
 * The bodies, one job a file: tool_cloud_io.cpp, tool_files.cpp, tool_streams.cpp, tool_fields.cpp,
 * tool_options.cpp, tool_progress.cpp.
 */
#pragma once

#include <pcl_ppss/common/limits.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/io/cloud_fields.h>
#include <pcl_ppss/io/cloud_reader.h>
#include <pcl_ppss/mls_surface.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace tools {

/** \brief The reader's (pcl_ppss/io/cloud_reader.h): the console silenced around PCL's readers and
 * writers, the largest |coordinate| loadCloud accepts, a path's extension and whether it is a cloud's. */
using io::extensionOf;
using io::isCloudExtension;
using io::max_coordinate;
using io::ScopedQuietConsole;
/** \brief A field's value as double (pcl_ppss/io/cloud_fields.h). */
using io::fieldValue;

/** \brief The largest |gain| of -gains: the library's (pcl_ppss/common/limits.h). */
using pcl_ppss::max_gain;

/** \brief The highest level -level and STREAM.ppss@k accept: the stream format's own limit. */
int maxStreamLevel ();

/** \brief \a ok; when false, \a error (an io layer's message: "PATH: reason") printed as the tool's one
 * error line, a period added. */
bool printedIfFailed (bool ok, const std::string& error);

/** \brief io::loadCloud (the guarded reader: a PCD or PLY file's xyz into \a cloud, non-finite points
 * dropped), printing its error as one line: false on a missing, unreadable or empty file.
 * \param[out] non_finite number of NaN/Inf points dropped
 * \param[out] blob_out when given, the file's fields as read (e.g. for its colour, attribute_fields.h)
 * \param[out] pixels_out when given, each kept point's index in the file (its pixel, row-major, in an
 * organized cloud: blob_out's width and height) */
bool loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite,
                pcl::PCLPointCloud2* blob_out = nullptr, std::vector<std::uint32_t>* pixels_out = nullptr);

/** \brief io::checkInputFile, printing its error: \a path is a regular, readable file (not a directory,
 * device, FIFO or socket, which would make a reader fail, read forever or block).
 * \param[out] size the file's size in bytes, when not null */
bool checkInputFile (const std::string& path, std::size_t* size = nullptr);

/** \brief io::checkDeclaredSize, printing its error: checkInputFile, then the PCD or PLY header of
 * \a path does not declare more data than the file holds (binary: the records' bytes; ascii: at least 2
 * bytes per value; binary_compressed: its two sizes), so that PCL never allocates for a count the file
 * cannot back. */
bool checkDeclaredSize (const std::string& path);

/** \brief Every output can be written before any work starts: its directory exists and is writable,
 * it is not a directory, not the same file as one of \a inputs (st_dev/st_ino), and no two outputs
 * are one file. Prints one error and returns false otherwise. */
bool checkOutputPaths (const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

/** \brief Outputs written all or none: add() writes each to a temporary file beside it (every write,
 * the flush, fsync and close checked; on failure the temporary is removed and the error names the
 * cause, e.g. a full disk), commit() renames them all into place. Uncommitted temporaries are removed
 * by the destructor, so an old file at the output path is kept on any failure. */
class OutputFiles
{
public:
  OutputFiles ();
  ~OutputFiles ();
  OutputFiles (const OutputFiles&) = delete;
  OutputFiles& operator= (const OutputFiles&) = delete;

  /** \brief A binary PCD or binary PLY (by \a path's extension) of \a cloud's fields, packed. */
  bool addCloud (const std::string& path, const pcl::PCLPointCloud2& cloud);
  bool addBytes (const std::string& path, const std::vector<std::uint8_t>& bytes);
  bool commit ();

private:
  bool add (const std::string& path, const std::function<bool (std::FILE*)>& write);
  struct Pending;
  std::vector<Pending> pending_;
};

/** \brief Write \a cloud (binary PCD or binary PLY, by extension) to a temporary file beside
 * \a path and rename it into place, so that a failure never leaves a half-written file. */
template <typename PointT>
bool saveCloudAtomically (const std::string& path, const pcl::PointCloud<PointT>& cloud);
/** \brief The same for a cloud with arbitrary fields (e.g. after appendFloatField). */
bool saveCloudAtomically (const std::string& path, const pcl::PCLPointCloud2& cloud);

/** \brief Writes \a bytes to \a path through a temporary file in the same directory and a rename,
 * so that \a path is never left half written; prints the error and returns false on failure. */
bool saveBytesAtomically (const std::string& path, const std::vector<std::uint8_t>& bytes);

/** \brief The whole file \a path (checkInputFile first; at most its size at that moment); prints the
 * error and returns false when it cannot be read. */
bool readFileBytes (const std::string& path, std::vector<std::uint8_t>& bytes);

/** \brief Reads the stream \a path (readFileBytes) and decodes levels 0..\a level (-1: all) with
 * \a codec as configured by the caller; prints "<path>: <the codec's error>." and returns false on
 * failure. */
bool decodeStreamFile (const std::string& path, PPSSCodec<pcl::PointXYZ>& codec,
                       pcl::PointCloud<pcl::PointNormal>& cloud, int level);

/** \brief Every point of a result (decoded, refined, filtered) is finite and within max_gain x
 * max_coordinate; else one error naming \a path and the remedy (smaller gains), and false. */
bool checkFinitePoints (const std::string& path, const pcl::PointCloud<pcl::PointNormal>& cloud);

/** \brief The first \a count points of \a hierarchy (P_k for prefixSize (k); hierarchyToCloud's PointNormal)
 * with two float fields more: level (0 = base set) and displacement (Eq. 4; 0 for the base set). */
pcl::PCLPointCloud2 levelCloud (const refine::Hierarchy& hierarchy, std::size_t count);

/** \brief Add a FLOAT32 field \a name with one value per point to \a cloud (e.g. "level" or
 * "displacement", which ppss_view colours by). \return false when the sizes differ. */
bool appendFloatField (pcl::PCLPointCloud2& cloud, const std::string& name, const std::vector<float>& values);
/** \brief \a cloud as toPCLPointCloud2 gives it, with float fields after its own (appendFloatFields),
 * in one buffer: the points are copied once. The cloud alone when a column's size differs. */
pcl::PCLPointCloud2 cloudWithFloatFields (const pcl::PointCloud<pcl::PointNormal>& cloud,
                                          const std::vector<std::string>& names,
                                          const std::vector<const std::vector<float>*>& columns);
/** \brief Several float fields at once (one copy of the data); false when a column's size is not
 * the cloud's point count or the lists' sizes differ. */
bool appendFloatFields (pcl::PCLPointCloud2& cloud, const std::vector<std::string>& names,
                        const std::vector<const std::vector<float>*>& columns);

/** \brief Every tool's -h / --help / no-argument convention: with no argument, or with -h or --help
 * anywhere, prints \a print_help (argv[0]) and returns true with \a exit_code EXIT_FAILURE (no
 * argument) or EXIT_SUCCESS; false otherwise (go on). */
bool helpRequested (int argc, char** argv, void (*print_help) (const char* name), int& exit_code);

/** \brief Split the command line into positional arguments (files) and options: an option given
 * twice, a value option followed by nothing or by another option, and an unknown option are each
 * refused with one message naming the option.
 * \param[in] value_flags the options that take a value (the value is skipped here, parsed later)
 * \param[in] switches the options without a value
 * \param[out] positional the remaining arguments, in order
 * \return false (after printing an error) on an option that is neither */
bool splitArguments (int argc, char** argv, const std::vector<std::string>& value_flags,
                     const std::vector<std::string>& switches, std::vector<std::string>& positional);

/** \brief The IN OUT pair of a tool's command line: splitArguments, then exactly two positional
 * arguments of which OUT has a cloud extension (.pcd or .ply), or \a output_extension when given,
 * and can be written (checkOutputPaths: not IN, in a writable directory). Prints one error and
 * returns false otherwise. */
bool inputAndOutputPaths (int argc, char** argv, const std::vector<std::string>& value_flags,
                          const std::vector<std::string>& switches, std::string& in_path, std::string& out_path,
                          const std::string& output_extension = "");

/** \brief Option value parsing that tells a missing flag from a malformed one.
 * \return false (after printing an error) when the flag is present but its value is not a number
 * within [min_value, max_value]; true otherwise, with \a value unchanged when the flag is absent. */
bool parseDoubleOption (int argc, char** argv, const char* flag, double& value, double min_value, double max_value);
bool parseIntOption (int argc, char** argv, const char* flag, int& value, int min_value, int max_value);
/** \brief An integer option whose range \a check tells: "" (accepted) or the message printed. */
bool parseCheckedIntOption (int argc, char** argv, const char* flag, int& value,
                            const std::function<std::string (long long)>& check);
/** \brief -threads: 0..max_threads, with threadsError's message (pcl_ppss/common/thread_count.h). */
bool parseThreadsOption (int argc, char** argv, int& threads);
/** \brief A level count in [\a min_levels, \a max_levels], with levelsError's message. */
bool parseLevelsOption (int argc, char** argv, const char* flag, int& levels, int min_levels, int max_levels);
/** \brief \a value becomes the text after \a flag when it is one of \a choices (unchanged when the flag
 * is absent); false, with a message naming the choices, when it has no value or another one. */
bool parseChoiceOption (int argc, char** argv, const char* flag, const std::vector<std::string>& choices,
                        std::string& value);
/** \brief -kernel compact|gaussian into \a kernel (unchanged when absent). */
bool parseKernelOption (int argc, char** argv, mls::WeightKernel& kernel);

/** \brief A Gaussian width option (-width): a number, and > 0 when given (absent: \a h stays as it
 * is, 0 meaning "derive from the data"). */
bool parseWidthOption (int argc, char** argv, const char* flag, double& h);

/** \brief A -width left at 0 ("derive it"): \a factor x estimatePointSpacing (cloud), printed.
 * \return false (after printing an error naming \a path) when the cloud has no usable spacing. */
bool deriveWidth (const pcl::PointCloud<pcl::PointXYZ>& cloud, double factor, const std::string& path, double& width);

/** \brief An option's old name and its new one. */
struct RenamedFlag
{
  const char* old_name;
  const char* new_name;
};

/** \brief Old option names, accepted for one release: each old name in \a argv is replaced by its new
 * one, after one line "TOOL: -old is deprecated; use -new" on stderr, so that the parsers see only new
 * names. Giving both names of one option, or the old one twice, is refused with one error (false). */
bool acceptRenamedFlags (int argc, char** argv, const std::vector<RenamedFlag>& renamed);

/** \brief A shell's getErrorMessage() without its "[pcl_ppss::Class::method] " tag: the reason, which
 * the tools print after the file it concerns. */
std::string withoutClassTag (const std::string& message);

/** \brief A progress callback printing "label: NN%" on stderr (only when stderr is a terminal or
 * the job is long), ending the line at 100%. */
ProgressCallback makeProgressPrinter (const std::string& label);

/** \brief Progress of a long job on stderr that never goes quiet: a line "label: NN% after T s" at
 * every 10% past the first second, and a thread that repeats the last known percentage with the elapsed time
 * whenever nothing was printed for a while (5 s; the environment variable PCL_PPSS_PROGRESS_SECONDS
 * sets another interval), so that a job whose stages report rarely still shows it is working. */
class ProgressPrinter
{
public:
  explicit ProgressPrinter (const std::string& label);
  ~ProgressPrinter ();
  ProgressPrinter (const ProgressPrinter&) = delete;
  ProgressPrinter& operator= (const ProgressPrinter&) = delete;
  ProgressCallback callback () const;

private:
  struct State;
  std::shared_ptr<State> state_;
};

/** \brief Before the work: \a estimated_points (L) is the points a job of L levels makes; refuses
 * (memoryError's message: \a names, the estimate, the budget and the largest L that fits) when
 * \a levels would need more than memoryBudgetBytes (pcl_ppss/common/limits.h). */
bool checkLevelsFitMemory (const pcl_ppss::MemoryCheckNames& names, int levels,
                           const std::function<double (int)>& estimated_points);

/** \brief Diagonal of the axis-aligned bounding box of \a cloud's finite points. */
double boundingBoxDiagonal (const pcl::PointCloud<pcl::PointXYZ>& cloud);

} // namespace tools
} // namespace pcl_ppss
