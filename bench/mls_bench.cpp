// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file mls_bench.cpp
 * \brief MLS smoothing benchmark: pcl_ppss::MLSSmoothing against pcl::MovingLeastSquares in the
 * same run, on the bundled bunny and on a synthetic height field, with 1 and 2 threads.
 *
 * Every measurement runs in a forked child of its own that loads (or generates) the input itself,
 * so that one method's allocations never show in another's peak memory. The child reports through
 * a pipe:
 * - the wall time of process() alone (std::chrono::steady_clock; both operators build their
 *   kd-tree inside process(), so it is included for both),
 * - its peak RSS: getrusage (RUSAGE_SELF) ru_maxrss read right after process() returns, before any
 *   evaluation, next to the same value read just before process() (the input alone),
 * - two hashes of the output's bytes (one in order, one order-free) for the thread-count check,
 * - once per method and dataset, the accuracy of the output.
 * The parent holds no cloud and never enters an OpenMP region, so the children start small and
 * fork safely. The parent reaps each child with wait4() and reports crashes and timeouts.
 */

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/eval/triangle_mesh.h>
#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/point_spacing.h>

#include "bench_common.h"
#include "synthetic_surface.h"

#include <pcl/PolygonMesh.h>
#include <pcl/common/common.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/pcl_config.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <Eigen/Core>

#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdarg>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace pcl_ppss_bench;

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using CloudOut = pcl::PointCloud<pcl::PointNormal>;

/** \brief Neighbours within cutoff * h for every method (pcl_ppss's default). */
constexpr double neighbour_cutoff = 3.0;
/** \brief Degree of the local polynomial for every method. */
constexpr int polynomial_order = 2;
/** \brief Distances are reported in units of 1e-4 of the bounding-box diagonal. */
constexpr double distance_unit = 1e-4;
/** \brief The thread counts compared. */
constexpr std::array<unsigned int, 2> thread_counts = {1u, 2u};

enum class Dataset
{
  Bunny,
  Synthetic
};

enum class Method
{
  Input,         ///< no method: the raw input, for reference (accuracy and the input's memory)
  PclEqual,      ///< PCL's MLS fit (pcl::MLSResult::computeMLSSurface + projectQueryPoint, as
                 ///< pcl::MovingLeastSquares runs it) with our weights exp(-d^2 / h^2), radius cutoff * h
  PclDefault,    ///< pcl::MovingLeastSquares, radius cutoff * h, PCL's Gaussian exp(-d^2 / radius^2)
  PpssEqual,     ///< pcl_ppss::MLSSmoothing, h, cutoff, order 2, default plane rounds
  PpssLinear,    ///< the same with setMaxRounds (0): the linear reference plane (ablation)
  PpssSettled,   ///< the same with setMaxSettleSteps (1): idempotent output, a second projection
  CheckSqrGauss, ///< check, run once: pcl::MovingLeastSquares with setSqrGaussParam (h^2) as well
  CheckHarness   ///< check, run once: the PclEqual loop with PCL's default weights
};

constexpr std::array<Method, 5> timed_methods = {Method::PclEqual, Method::PclDefault, Method::PpssEqual,
                                                 Method::PpssLinear, Method::PpssSettled};
/** \brief One-shot checks (1 thread, once per dataset), compared with PclDefault's bytes. */
constexpr std::array<Method, 2> check_methods = {Method::CheckSqrGauss, Method::CheckHarness};

const char*
datasetName (Dataset dataset)
{
  return dataset == Dataset::Bunny ? "bunny" : "synthetic";
}

const char*
methodName (Method method)
{
  switch (method)
  {
  case Method::Input:
    return "input cloud (reference)";
  case Method::PclEqual:
    return "PCL MLS fit, equal kernel exp(-d^2/h^2)";
  case Method::PclDefault:
    return "PCL MovingLeastSquares, default Gaussian exp(-d^2/(3h)^2)";
  case Method::CheckSqrGauss:
    return "PCL MovingLeastSquares with setSqrGaussParam(h^2)";
  case Method::CheckHarness:
    return "PCL MLS fit loop with PCL's default Gaussian";
  case Method::PpssEqual:
    return "pcl_ppss MLSSmoothing";
  case Method::PpssLinear:
    return "pcl_ppss MLSSmoothing, max rounds 0 (linear plane)";
  case Method::PpssSettled:
    return "pcl_ppss MLSSmoothing, settled (idempotent, 2 projections)";
  }
  return "?";
}

const char*
methodShortName (Method method)
{
  switch (method)
  {
  case Method::Input:
    return "input";
  case Method::PclEqual:
    return "pcl-equal";
  case Method::PclDefault:
    return "pcl-default";
  case Method::PpssEqual:
    return "ppss";
  case Method::PpssLinear:
    return "ppss-linear";
  case Method::PpssSettled:
    return "ppss-settled";
  case Method::CheckSqrGauss:
    return "check-sqr-gauss";
  case Method::CheckHarness:
    return "check-harness";
  }
  return "?";
}

bool
isCheck (Method method)
{
  return method == Method::CheckSqrGauss || method == Method::CheckHarness;
}

bool
isOurs (Method method)
{
  return method == Method::PpssEqual || method == Method::PpssLinear || method == Method::PpssSettled;
}

/** \brief Command-line options, each with a working default. */
struct Options
{
  int repeats = 3;
  bool bunny = true;
  bool synthetic = true;
  int points = 1000000;
  double noise = 0.1;    ///< standard deviation of the synthetic z noise, in grid spacings
  unsigned int seed = 1; ///< seed of the synthetic surface's jitter and noise
  int timeout = 1800;    ///< seconds one child may take before it is killed
  std::string data_dir = PCL_PPSS_BENCH_DATA_DIR;
};

/** \brief One measurement to run in a child. */
struct Job
{
  Dataset dataset = Dataset::Bunny;
  Method method = Method::Input;
  unsigned int threads = 1;
  bool accuracy = false; ///< also evaluate the output's accuracy (after the timing and the RSS)
  double h = 0.0;        ///< Gaussian width, from the dataset's Input job
};

/** \brief What a child reports: plain bytes through a pipe. */
struct Measurement
{
  bool ok = false;
  char message[240] = {};
  double seconds = 0.0;
  long baseline_rss_kib = 0; ///< ru_maxrss with the input loaded, before process()
  long peak_rss_kib = 0;     ///< ru_maxrss right after process()
  std::uint64_t input_points = 0;
  std::uint64_t output_points = 0;
  std::uint64_t ordered_hash = 0;   ///< FNV-1a over the output's fields, point by point
  std::uint64_t unordered_hash = 0; ///< sum of per-point FNV-1a hashes: the same set in any order
  double spacing = 0.0;
  double h = 0.0;
  double diagonal = 0.0; ///< bounding-box diagonal the distances are divided by
  bool has_accuracy = false;
  double mean_distance = 0.0;
  double rms_distance = 0.0;
  double max_distance = 0.0;
  std::uint64_t status_counts[5] = {};
  std::uint64_t skipped_non_finite = 0;
};

void
setMessage (Measurement& m, const std::string& text)
{
  std::snprintf (m.message, sizeof (m.message), "%s", text.c_str ());
}

// ------------------------------------------------------------------------------------------ data

// The synthetic surface (HeightField, gridColumns, generateSynthetic): bench/synthetic_surface.h.
using pcl_ppss_bench::generateSynthetic;
using pcl_ppss_bench::gridColumns;
using pcl_ppss_bench::HeightField;

std::string
bunnyCloudPath (const Options& options)
{
  return options.data_dir + "/bunny.pcd";
}

std::string
bunnyMeshPath (const Options& options)
{
  return options.data_dir + "/bunny.ply";
}

/** \brief Load or generate the dataset's input cloud. */
bool
loadInput (const Options& options, Dataset dataset, Cloud& cloud, std::string& error)
{
  if (dataset == Dataset::Synthetic)
  {
    generateSynthetic (static_cast<std::size_t> (options.points), options.noise, options.seed, cloud);
    return true;
  }
  if (pcl::io::loadPCDFile<pcl::PointXYZ> (bunnyCloudPath (options), cloud) < 0 || cloud.empty ())
  {
    error = "cannot read " + bunnyCloudPath (options);
    return false;
  }
  return true;
}

// ------------------------------------------------------------------------------------------ child

long
peakRssKib ()
{
  rusage usage{};
  getrusage (RUSAGE_SELF, &usage);
  return usage.ru_maxrss; // KiB on Linux
}

constexpr std::uint64_t fnv_offset = 14695981039346656037ull;
constexpr std::uint64_t fnv_prime = 1099511628211ull;

void
hashFloat (std::uint64_t& hash, float value)
{
  unsigned char bytes[sizeof (float)];
  std::memcpy (bytes, &value, sizeof (float));
  for (const unsigned char b : bytes)
  {
    hash ^= b;
    hash *= fnv_prime;
  }
}

/** \brief Hashes of the output's bytes (x, y, z, normal, curvature of every point; PointNormal's
 * padding is left out): in order, and order-free (sum of per-point hashes). */
void
hashCloud (const CloudOut& cloud, std::uint64_t& ordered, std::uint64_t& unordered)
{
  ordered = fnv_offset;
  unordered = 0;
  for (const auto& p : cloud)
  {
    std::uint64_t point_hash = fnv_offset;
    for (const float v : {p.x, p.y, p.z, p.normal_x, p.normal_y, p.normal_z, p.curvature})
    {
      hashFloat (ordered, v);
      hashFloat (point_hash, v);
    }
    unordered += point_hash;
  }
  hashFloat (ordered, static_cast<float> (cloud.size ()));
}

/** \brief PCL's MLS fit per point, as pcl::MovingLeastSquares runs it with SIMPLE projection and
 * no upsampling (radius search; at least 3 neighbours, else the point is dropped;
 * pcl::MLSResult::computeMLSSurface, from the installed pcl_surface library; projectQueryPoint),
 * but with the weight function given: pcl::MovingLeastSquares 1.13 ignores setSqrGaussParam and
 * always weighs by exp(-d^2 / radius^2). Output in input order.
 * \param[in] sqr_gauss the Gaussian's parameter: weights exp(-d^2 / sqr_gauss) */
void
pclFit (const Cloud::ConstPtr& cloud, double radius, double sqr_gauss, unsigned int threads, CloudOut& output)
{
  pcl::search::KdTree<pcl::PointXYZ> tree (false); // what pcl::MovingLeastSquares builds
  tree.setInputCloud (cloud);
  const int n = static_cast<int> (cloud->size ());
  const int nr_coeff = (polynomial_order + 1) * (polynomial_order + 2) / 2;
  const std::function<double (double)> weight = [sqr_gauss] (double sq_dist) {
    return std::exp (-sq_dist / sqr_gauss);
  };
  std::vector<pcl::PointNormal> projected (cloud->size ());
  std::vector<char> kept (cloud->size (), 0);
#pragma omp parallel for default(none) shared(cloud, tree, projected, kept, weight) firstprivate(n, radius, nr_coeff)  \
  schedule(dynamic, 1000) num_threads(threads)
  for (int i = 0; i < n; ++i)
  {
    pcl::Indices neighbours;
    std::vector<float> sqr_distances;
    tree.radiusSearch (i, radius, neighbours, sqr_distances);
    if (neighbours.size () < 3)
      continue;
    pcl::MLSResult result;
    result.computeMLSSurface<pcl::PointXYZ> (*cloud, i, neighbours, radius, polynomial_order, weight);
    const pcl::MLSResult::MLSProjectionResults proj = result.projectQueryPoint (pcl::MLSResult::SIMPLE, nr_coeff);
    pcl::PointNormal& out = projected[i];
    out.x = static_cast<float> (proj.point[0]);
    out.y = static_cast<float> (proj.point[1]);
    out.z = static_cast<float> (proj.point[2]);
    out.normal_x = static_cast<float> (proj.normal[0]);
    out.normal_y = static_cast<float> (proj.normal[1]);
    out.normal_z = static_cast<float> (proj.normal[2]);
    out.curvature = result.curvature;
    kept[i] = 1;
  }
  output.clear ();
  output.reserve (cloud->size ());
  for (std::size_t i = 0; i < projected.size (); ++i)
    if (kept[i])
      output.push_back (projected[i]);
  output.width = static_cast<std::uint32_t> (output.size ());
  output.height = 1;
  output.is_dense = true;
}

/** \brief Run the job's method on \a cloud, timing process() (or the fit loop) only. */
bool
runMethod (const Job& job, const Cloud::ConstPtr& cloud, CloudOut& output, Measurement& m)
{
  using Clock = std::chrono::steady_clock;
  const double radius = neighbour_cutoff * job.h;
  switch (job.method)
  {
  case Method::PclEqual:
  case Method::CheckHarness:
  {
    const double sqr_gauss = job.method == Method::PclEqual ? job.h * job.h : radius * radius;
    const auto start = Clock::now ();
    pclFit (cloud, radius, sqr_gauss, job.threads, output);
    m.seconds = std::chrono::duration<double> (Clock::now () - start).count ();
    break;
  }
  case Method::PclDefault:
  case Method::CheckSqrGauss:
  {
    pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
    mls.setInputCloud (cloud);
    mls.setPolynomialOrder (polynomial_order);
    mls.setComputeNormals (true);
    mls.setProjectionMethod (pcl::MLSResult::SIMPLE);
    mls.setUpsamplingMethod (pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal>::NONE);
    mls.setSearchRadius (radius); // also sets sqr_gauss = radius^2
    if (job.method == Method::CheckSqrGauss)
      mls.setSqrGaussParam (job.h * job.h); // after setSearchRadius, which overwrites it
    mls.setNumberOfThreads (job.threads);
    const auto start = Clock::now ();
    mls.process (output);
    m.seconds = std::chrono::duration<double> (Clock::now () - start).count ();
    break;
  }
  case Method::PpssEqual:
  case Method::PpssLinear:
  case Method::PpssSettled:
  {
    pcl_ppss::MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> mls;
    mls.setInputCloud (cloud);
    mls.setGaussianWidth (job.h);
    mls.setPolynomialOrder (polynomial_order);
    mls.setCutoff (neighbour_cutoff);
    if (job.method == Method::PpssLinear)
      mls.setMaxRounds (0);
    if (job.method == Method::PpssSettled)
      mls.setMaxSettleSteps (1);
    mls.setNumberOfThreads (job.threads);
    const auto start = Clock::now ();
    mls.process (output);
    m.seconds = std::chrono::duration<double> (Clock::now () - start).count ();
    const auto& counts = mls.getStatusCounts ();
    for (std::size_t i = 0; i < counts.size () && i < 5; ++i)
      m.status_counts[i] = counts[i];
    m.skipped_non_finite = mls.getSkippedNonFiniteCount ();
    break;
  }
  case Method::Input:
    break;
  }
  if (output.empty ())
  {
    setMessage (m, "the method returned an empty cloud");
    return false;
  }
  return true;
}

/** \brief Accuracy of \a positions: distance to the bunny's mesh, or to the analytic surface. */
bool
evaluateAccuracy (const Options& options, Dataset dataset, const Cloud& input,
                  const std::vector<Eigen::Vector3d>& positions, Measurement& m)
{
  if (dataset == Dataset::Bunny)
  {
    pcl::PolygonMesh polygon_mesh;
    pcl_ppss::eval::TriangleMesh mesh;
    if (pcl::io::loadPLYFile (bunnyMeshPath (options), polygon_mesh) < 0 ||
        !pcl_ppss::eval::fromPolygonMesh (polygon_mesh, mesh))
    {
      setMessage (m, "cannot read the mesh " + bunnyMeshPath (options) + ": no accuracy");
      return false;
    }
    const pcl_ppss::eval::TriangleMeshDistance distance (mesh);
    const pcl_ppss::eval::DistanceStats stats = pcl_ppss::eval::meshAccuracy (positions, distance);
    m.diagonal = pcl_ppss::eval::boundingBoxDiagonal (mesh);
    m.mean_distance = stats.mean;
    m.rms_distance = stats.rms;
    m.max_distance = stats.max;
  }
  else
  {
    const HeightField field;
    double sum = 0.0;
    double sum2 = 0.0;
    double max = 0.0;
    for (const auto& p : positions)
    {
      const double d = field.distance (p);
      sum += d;
      sum2 += d * d;
      max = std::max (max, d);
    }
    const double count = static_cast<double> (std::max<std::size_t> (positions.size (), 1));
    pcl::PointXYZ min_pt, max_pt;
    pcl::getMinMax3D (input, min_pt, max_pt);
    m.diagonal = (max_pt.getVector3fMap () - min_pt.getVector3fMap ()).cast<double> ().norm ();
    m.mean_distance = sum / count;
    m.rms_distance = std::sqrt (sum2 / count);
    m.max_distance = max;
  }
  m.has_accuracy = true;
  return true;
}

template <typename PointT>
std::vector<Eigen::Vector3d>
positionsOf (const pcl::PointCloud<PointT>& cloud)
{
  std::vector<Eigen::Vector3d> positions;
  positions.reserve (cloud.size ());
  for (const auto& p : cloud)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      positions.emplace_back (p.x, p.y, p.z);
  return positions;
}

/** \brief The body of a child. */
Measurement
measure (const Options& options, const Job& job)
{
  Measurement m;
  Cloud::Ptr cloud (new Cloud);
  std::string error;
  if (!loadInput (options, job.dataset, *cloud, error))
  {
    setMessage (m, error);
    return m;
  }
  m.input_points = cloud->size ();
  m.baseline_rss_kib = peakRssKib ();

  if (job.method == Method::Input)
  {
    // The dataset's preparation: h for the other jobs, and the raw input's accuracy.
    m.peak_rss_kib = m.baseline_rss_kib;
    m.spacing = pcl_ppss::estimatePointSpacing (*cloud);
    m.h = pcl_ppss::default_h_over_spacing * m.spacing;
    if (!(m.h > 0.0))
    {
      setMessage (m, "estimatePointSpacing returned no spacing");
      return m;
    }
    m.output_points = m.input_points;
    m.ok = true;
    if (job.accuracy)
      evaluateAccuracy (options, job.dataset, *cloud, positionsOf (*cloud), m);
    return m;
  }

  m.h = job.h;
  CloudOut output;
  if (!runMethod (job, cloud, output, m))
    return m;
  m.peak_rss_kib = peakRssKib ();
  m.output_points = output.size ();
  hashCloud (output, m.ordered_hash, m.unordered_hash);
  m.ok = true;
  if (job.accuracy)
    evaluateAccuracy (options, job.dataset, *cloud, positionsOf (output), m);
  return m;
}

// ------------------------------------------------------------------------------------------ parent

/** \brief Run \a job in a forked child and collect its report; a crash or a timeout gives a
 * failed measurement saying so. */
Measurement
runInChild (const Options& options, const Job& job)
{
  Measurement m;
  int fds[2];
  if (pipe (fds) != 0)
  {
    setMessage (m, std::string ("pipe failed: ") + std::strerror (errno));
    return m;
  }
  std::fflush (stdout);
  std::fflush (stderr);
  const pid_t pid = fork ();
  if (pid < 0)
  {
    close (fds[0]);
    close (fds[1]);
    setMessage (m, std::string ("fork failed: ") + std::strerror (errno));
    return m;
  }
  if (pid == 0)
  {
    close (fds[0]);
    alarm (static_cast<unsigned int> (options.timeout));
    Measurement result;
    try
    {
      result = measure (options, job);
    }
    catch (const std::exception& e)
    {
      result = Measurement ();
      setMessage (result, std::string ("exception: ") + e.what ());
    }
    const char* bytes = reinterpret_cast<const char*> (&result);
    std::size_t written = 0;
    while (written < sizeof (result))
    {
      const ssize_t n = write (fds[1], bytes + written, sizeof (result) - written);
      if (n <= 0)
        _exit (3);
      written += static_cast<std::size_t> (n);
    }
    close (fds[1]);
    std::fflush (stdout);
    std::fflush (stderr);
    _exit (0);
  }

  close (fds[1]);
  Measurement received;
  char* bytes = reinterpret_cast<char*> (&received);
  std::size_t got = 0;
  while (got < sizeof (received))
  {
    const ssize_t n = read (fds[0], bytes + got, sizeof (received) - got);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      break;
    got += static_cast<std::size_t> (n);
  }
  close (fds[0]);
  int status = 0;
  rusage usage{};
  while (wait4 (pid, &status, 0, &usage) < 0 && errno == EINTR)
  {}
  if (got == sizeof (received))
    return received;
  if (WIFSIGNALED (status))
  {
    const int sig = WTERMSIG (status);
    setMessage (m, sig == SIGALRM ? format ("timeout after %d s", options.timeout)
                                  : format ("child killed by signal %d (%s)", sig, strsignal (sig)));
  }
  else
    setMessage (m, format ("child exited with status %d without a report", WEXITSTATUS (status)));
  return m;
}

/** \brief 3 significant digits with a k / M suffix. */
std::string
formatRate (double rate)
{
  if (!std::isfinite (rate))
    return "-";
  if (rate >= 1e6)
    return format ("%.3g M", rate / 1e6);
  if (rate >= 1e3)
    return format ("%.3g k", rate / 1e3);
  return format ("%.3g", rate);
}

std::string
formatSeconds (double seconds)
{
  if (!std::isfinite (seconds))
    return "-";
  return seconds < 10.0 ? format ("%.3f", seconds) : format ("%.2f", seconds);
}

std::string
formatMiB (long kib)
{
  return format ("%.0f", static_cast<double> (kib) / 1024.0);
}

struct Key
{
  Dataset dataset;
  Method method;
  unsigned int threads;
  bool operator<(const Key& other) const
  {
    return std::tie (dataset, method, threads) < std::tie (other.dataset, other.method, other.threads);
  }
};

/** \brief All measurements of one method on one dataset with one thread count. */
struct Series
{
  std::vector<Measurement> runs;

  std::vector<double> seconds () const
  {
    std::vector<double> s;
    for (const auto& m : runs)
      if (m.ok)
        s.push_back (m.seconds);
    return s;
  }
  bool allOk () const
  {
    return !runs.empty () && std::all_of (runs.begin (), runs.end (), [] (const Measurement& m) { return m.ok; });
  }
  double medianSeconds () const { return median (seconds ()); }
  long peakRss () const
  {
    long peak = 0;
    for (const auto& m : runs)
      if (m.ok)
        peak = std::max (peak, m.peak_rss_kib);
    return peak;
  }
  const Measurement* firstOk () const
  {
    for (const auto& m : runs)
      if (m.ok)
        return &m;
    return nullptr;
  }
  const Measurement* withAccuracy () const
  {
    for (const auto& m : runs)
      if (m.ok && m.has_accuracy)
        return &m;
    return nullptr;
  }
};

void
printHelp (const char* program)
{
  std::printf (
    "Usage: %s [options]\n"
    "Compares pcl_ppss::MLSSmoothing with pcl::MovingLeastSquares (order 2, SIMPLE projection,\n"
    "normals, no upsampling) with 1 and 2 threads; prints a Markdown table.\n"
    "Options:\n"
    "  --repeats N      timed runs per method, dataset and thread count; the median is reported (default 3)\n"
    "  --dataset NAME   bunny, synthetic or all (default all)\n"
    "  --points N       size of the synthetic surface (default 1000000)\n"
    "  --noise S        synthetic z noise, standard deviation in grid spacings (default 0.1)\n"
    "  --seed N         seed of the synthetic jitter and noise (default 1)\n"
    "  --data-dir DIR   directory holding bunny.pcd and bunny.ply (default %s)\n"
    "  --timeout S      seconds one measurement may take before it is killed (default 1800)\n"
    "  -h, --help       this text\n",
    program, PCL_PPSS_BENCH_DATA_DIR);
}

/** \brief Parse the options; false (after an error message) on a malformed or unknown one. */
bool
parseOptions (int argc, char** argv, Options& options)
{
  using pcl::console::find_argument;
  using pcl::console::parse_argument;
  const std::vector<std::string> known = {"--repeats", "--dataset",  "--points", "--noise",
                                          "--seed",    "--data-dir", "--timeout"};
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (std::find (known.begin (), known.end (), arg) != known.end ())
    {
      ++i; // skip the value
      continue;
    }
    pcl::console::print_error ("Unknown argument '%s' (see --help).\n", argv[i]);
    return false;
  }
  const auto parse_int = [&] (const char* flag, int& value, int min_value, int max_value) {
    if (find_argument (argc, argv, flag) < 0)
      return true;
    int parsed = 0;
    if (parse_argument (argc, argv, flag, parsed) < 0 || parsed < min_value || parsed > max_value)
    {
      pcl::console::print_error ("%s expects an integer in [%d, %d].\n", flag, min_value, max_value);
      return false;
    }
    value = parsed;
    return true;
  };
  int seed = static_cast<int> (options.seed);
  if (!parse_int ("--repeats", options.repeats, 1, 1000) || !parse_int ("--points", options.points, 100, 200000000) ||
      !parse_int ("--seed", seed, 0, 2147483647) || !parse_int ("--timeout", options.timeout, 1, 86400))
    return false;
  options.seed = static_cast<unsigned int> (seed);
  if (find_argument (argc, argv, "--noise") >= 0)
  {
    double noise = -1.0;
    if (parse_argument (argc, argv, "--noise", noise) < 0 || !(noise >= 0.0) || !(noise <= 10.0))
    {
      pcl::console::print_error ("--noise expects a number in [0, 10].\n");
      return false;
    }
    options.noise = noise;
  }
  if (find_argument (argc, argv, "--dataset") >= 0)
  {
    std::string name;
    parse_argument (argc, argv, "--dataset", name);
    if (name == "bunny")
      options.synthetic = false;
    else if (name == "synthetic")
      options.bunny = false;
    else if (name != "all")
    {
      pcl::console::print_error ("--dataset expects bunny, synthetic or all, not '%s'.\n", name.c_str ());
      return false;
    }
  }
  if (find_argument (argc, argv, "--data-dir") >= 0)
  {
    if (parse_argument (argc, argv, "--data-dir", options.data_dir) < 0 || options.data_dir.empty ())
    {
      pcl::console::print_error ("--data-dir expects a directory.\n");
      return false;
    }
  }
  return true;
}

/** \brief "yes" when every run of both thread counts gave the same bytes. */
std::string
identityCell (const Series& one, const Series& two)
{
  std::vector<const Measurement*> runs;
  for (const auto* series : {&one, &two})
    for (const auto& m : series->runs)
      if (m.ok)
        runs.push_back (&m);
  if (runs.size () < 2 || !one.firstOk () || !two.firstOk ())
    return "-";
  bool same_bytes = true;
  bool same_set = true;
  for (const auto* m : runs)
  {
    same_bytes =
      same_bytes && m->ordered_hash == runs.front ()->ordered_hash && m->output_points == runs.front ()->output_points;
    same_set = same_set && m->unordered_hash == runs.front ()->unordered_hash &&
               m->output_points == runs.front ()->output_points;
  }
  if (same_bytes)
    return "yes";
  return same_set ? "no (same points, other order)" : "no";
}

/** \brief Every measurement of one benchmark run. */
struct Results
{
  std::vector<Dataset> datasets;
  std::map<Key, Series> series;
  std::map<Dataset, Measurement> inputs;
  bool any_failure = false;
};

/** \brief The jobs of one dataset that follow its preparation. */
std::size_t
jobsAfterPreparation (const Options& options)
{
  return static_cast<std::size_t> (options.repeats) * timed_methods.size () * thread_counts.size () +
         check_methods.size ();
}

/** \brief Runs one job in a child, logs it to stderr and files it under its key. */
void
runJob (const Options& options, Dataset dataset, const Measurement& input, Method method, unsigned int threads,
        int repeat, std::size_t& job_number, std::size_t total_jobs, Results& results)
{
  Job job;
  job.dataset = dataset;
  job.method = method;
  job.threads = threads;
  job.accuracy = repeat == 0 && threads == thread_counts.front () && !isCheck (method);
  job.h = input.h;
  const Measurement m = runInChild (options, job);
  ++job_number;
  results.series[Key{dataset, method, threads}].runs.push_back (m);
  const std::string head = format ("[%3zu/%zu] %s %-15s %uT run %d:", job_number, total_jobs, datasetName (dataset),
                                   methodShortName (method), threads, repeat + 1);
  if (m.ok)
    std::fprintf (stderr, "%s %8.3f s, %llu -> %llu points, peak RSS %s MiB%s%s\n", head.c_str (), m.seconds,
                  static_cast<unsigned long long> (m.input_points), static_cast<unsigned long long> (m.output_points),
                  formatMiB (m.peak_rss_kib).c_str (), m.message[0] ? ", " : "", m.message);
  else
  {
    results.any_failure = true;
    std::fprintf (stderr, "%s FAILED: %s\n", head.c_str (), m.message);
  }
}

/** \brief Prepares one dataset, then runs its timed jobs and its checks. */
void
runDataset (const Options& options, Dataset dataset, std::size_t& job_number, std::size_t total_jobs, Results& results)
{
  Job prepare;
  prepare.dataset = dataset;
  prepare.method = Method::Input;
  prepare.accuracy = true;
  const Measurement input = runInChild (options, prepare);
  ++job_number;
  if (!input.ok)
  {
    std::fprintf (stderr, "[%3zu/%zu] %s: preparation FAILED: %s\n", job_number, total_jobs, datasetName (dataset),
                  input.message);
    results.any_failure = true;
    job_number += jobsAfterPreparation (options);
    return;
  }
  results.inputs[dataset] = input;
  std::fprintf (stderr, "[%3zu/%zu] %s: %llu points, spacing %.6g, h %.6g%s%s\n", job_number, total_jobs,
                datasetName (dataset), static_cast<unsigned long long> (input.input_points), input.spacing, input.h,
                input.message[0] ? ", " : "", input.message);
  // Repeats outermost, so that slow drifts of the machine spread over all methods alike.
  for (int repeat = 0; repeat < options.repeats; ++repeat)
    for (const Method method : timed_methods)
      for (const unsigned int threads : thread_counts)
        runJob (options, dataset, input, method, threads, repeat, job_number, total_jobs, results);
  for (const Method method : check_methods)
    runJob (options, dataset, input, method, 1, 0, job_number, total_jobs, results);
}

/** \brief Every dataset's measurements. */
Results
runAll (const Options& options)
{
  Results results;
  if (options.bunny)
    results.datasets.push_back (Dataset::Bunny);
  if (options.synthetic)
    results.datasets.push_back (Dataset::Synthetic);
  const std::size_t total_jobs = results.datasets.size () * (1 + jobsAfterPreparation (options));
  std::size_t job_number = 0;
  for (const Dataset dataset : results.datasets)
    runDataset (options, dataset, job_number, total_jobs, results);
  return results;
}

/** \brief The setup line of one dataset: its source, size, spacing, h and distance unit. */
void
printDatasetLine (const Options& options, Dataset dataset, const Measurement& input)
{
  if (dataset == Dataset::Bunny)
    std::printf ("- bunny: %s, %llu points, spacing %.6g (estimatePointSpacing), h = 2 x spacing = %.6g; distances: "
                 "point-to-mesh (%s), unit 1e-4 of the mesh's bounding-box diagonal (%.6g)\n",
                 bunnyCloudPath (options).c_str (), static_cast<unsigned long long> (input.input_points), input.spacing,
                 input.h, bunnyMeshPath (options).c_str (), input.diagonal);
  else
  {
    const HeightField field;
    const double s = 1.0 / static_cast<double> (gridColumns (static_cast<std::size_t> (options.points)));
    std::printf ("- synthetic: z = %g sin(x/%g) cos(y/%g) on [0,1]^2, %llu points on a jittered grid of spacing %.6g "
                 "(jitter +-0.3 cell, seed %u), Gaussian z noise sigma = %g x grid spacing; estimated spacing %.6g, "
                 "h = 2 x spacing = %.6g; distances: |z - f| / sqrt(1 + |grad f|^2), unit 1e-4 of the input's "
                 "bounding-box diagonal (%.6g)\n",
                 field.amplitude, field.length, field.length, static_cast<unsigned long long> (input.input_points), s,
                 options.seed, options.noise, input.spacing, input.h, input.diagonal);
  }
}

/** \brief The report's list of how the benchmark ran: machine, build, methods, the datasets. */
void
printSetup (const Options& options, const Results& results, const std::string& command,
            const std::string& load_at_start, const std::string& load_at_end)
{
  const int affinity = affinityCpuCount ();
  std::printf ("\n## MLS smoothing benchmark\n\n");
  std::printf ("- command: `%s`\n", command.c_str ());
  std::printf ("- machine: nproc %d (%ld online), CPU %s, memory %s\n", affinity, sysconf (_SC_NPROCESSORS_ONLN),
               readFirstValue ("/proc/cpuinfo", "model name").c_str (),
               readFirstValue ("/proc/meminfo", "MemTotal").c_str ());
  std::printf ("- load average (1, 5, 15 min) at the start: %s, at the end: %s (other work on the machine "
               "distorts the timings, the 2-thread ones most)\n",
               load_at_start.c_str (), load_at_end.c_str ());
  std::printf ("- build: %s, compiler %s, PCL %s (pcl::MovingLeastSquares from the installed pcl_surface library)\n",
               PCL_PPSS_BENCH_BUILD_TYPE, __VERSION__, PCL_VERSION_PRETTY);
  std::printf ("- every method: neighbours within %.0f h, polynomial order %d, output pcl::PointNormal with normals; "
               "PCL: SIMPLE projection, no upsampling\n",
               neighbour_cutoff, polynomial_order);
  std::printf ("- PCL equal kernel: pcl::MovingLeastSquares 1.13 ignores setSqrGaussParam (its fit always weighs by "
               "exp(-d^2/radius^2); see the checks below), so that row runs PCL's own per-point fit "
               "(pcl::MLSResult::computeMLSSurface from pcl_surface, then projectQueryPoint SIMPLE) in a plain OpenMP "
               "loop over a pcl::search::KdTree, with the weight exp(-d^2/h^2); PCL's plane stays an unweighted "
               "PCA of the 3h ball, only its polynomial is weighted\n");
  std::printf ("- timing: wall time of process() (of the loop for the PCL equal-kernel row), kd-tree build included "
               "for every method, median of %d run(s), each in a fresh forked process; points/s = input points / "
               "time; time/point ratios are per input point\n",
               options.repeats);
  std::printf ("- peak RSS: ru_maxrss of the measuring process right after process(), input included "
               "(the input row: the input alone)\n");
  for (const auto& [dataset, input] : results.inputs)
    printDatasetLine (options, dataset, input);
}

/** \brief "mean | RMS" of a measurement's distances in the report's unit, "- | -" without them. */
std::string
accuracyCells (const Measurement* m)
{
  if (!m || !m->has_accuracy || !(m->diagonal > 0.0))
    return std::string ("- | -");
  const double unit = distance_unit * m->diagonal;
  return format ("%.3f | %.3f", m->mean_distance / unit, m->rms_distance / unit);
}

/** \brief The summary table's row of one timed method on one dataset. */
void
printMethodRow (Dataset dataset, Method method, const Measurement& input, Results& results)
{
  const Series& pcl_one = results.series[Key{dataset, Method::PclEqual, 1}];
  const Series& pcl_two = results.series[Key{dataset, Method::PclEqual, 2}];
  const Series& one = results.series[Key{dataset, method, 1}];
  const Series& two = results.series[Key{dataset, method, 2}];
  const double n = static_cast<double> (input.input_points);
  const double t1 = one.medianSeconds ();
  const double t2 = two.medianSeconds ();
  const Measurement* first = one.firstOk () ? one.firstOk () : two.firstOk ();
  std::string points_cell = "FAILED";
  if (first)
    points_cell = format ("%llu / %llu", static_cast<unsigned long long> (first->output_points),
                          static_cast<unsigned long long> (first->input_points));
  if (!one.allOk () || !two.allOk ())
    points_cell += " (some runs FAILED)";
  std::printf (
    "| %s | %s | %s | %s | %s | %s | %s | %s | %s, %s | %s, %s | %s | %s |\n", datasetName (dataset),
    methodName (method), points_cell.c_str (), formatSeconds (t1).c_str (), formatRate (n / t1).c_str (),
    formatSeconds (t2).c_str (), formatRate (n / t2).c_str (),
    std::isfinite (t1 / t2) ? format ("%.2f", t1 / t2).c_str () : "-",
    std::isfinite (t1 / pcl_one.medianSeconds ()) ? format ("%.2f", t1 / pcl_one.medianSeconds ()).c_str () : "-",
    std::isfinite (t2 / pcl_two.medianSeconds ()) ? format ("%.2f", t2 / pcl_two.medianSeconds ()).c_str () : "-",
    one.firstOk () ? formatMiB (one.peakRss ()).c_str () : "-",
    two.firstOk () ? formatMiB (two.peakRss ()).c_str () : "-", accuracyCells (one.withAccuracy ()).c_str (),
    identityCell (one, two).c_str ());
}

/** \brief The summary table: a row per dataset's input and per timed method. */
void
printSummary (Results& results)
{
  std::printf ("\n| dataset | method | points out / in | time 1T [s] | points/s 1T | time 2T [s] | points/s 2T | "
               "speed-up 2T/1T | time/point vs PCL equal (1T, 2T) | peak RSS 1T, 2T [MiB] | mean dist [1e-4 diag] | "
               "RMS dist [1e-4 diag] | 1T = 2T bytes |\n");
  std::printf ("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  for (const Dataset dataset : results.datasets)
  {
    const auto input_it = results.inputs.find (dataset);
    if (input_it == results.inputs.end ())
    {
      std::printf ("| %s | FAILED: preparation | | | | | | | | | | | |\n", datasetName (dataset));
      continue;
    }
    const Measurement& input = input_it->second;
    std::printf ("| %s | %s | %llu | - | - | - | - | - | - | %s | %s | - |\n", datasetName (dataset),
                 methodName (Method::Input), static_cast<unsigned long long> (input.input_points),
                 formatMiB (input.baseline_rss_kib).c_str (), accuracyCells (&input).c_str ());
    for (const Method method : timed_methods)
      printMethodRow (dataset, method, input, results);
  }
}

/** \brief The details line of one series: its times, memory, hashes, statuses and messages. */
void
printSeriesDetails (Dataset dataset, Method method, unsigned int threads, const Series& series)
{
  std::printf ("- %s %s %uT: times [s]", datasetName (dataset), methodShortName (method), threads);
  for (const auto& m : series.runs)
    std::printf (m.ok ? " %.3f" : " FAILED", m.seconds);
  const Measurement* m = series.firstOk ();
  if (m)
  {
    std::printf ("; RSS before/after process() %s/%s MiB; output hash %016llx (order-free %016llx)",
                 formatMiB (m->baseline_rss_kib).c_str (), formatMiB (series.peakRss ()).c_str (),
                 static_cast<unsigned long long> (m->ordered_hash),
                 static_cast<unsigned long long> (m->unordered_hash));
    if (isOurs (method))
      std::printf (
        "; statuses ok %llu, reduced degree %llu, not converged %llu, too few neighbours %llu, "
        "degenerate %llu, non-finite skipped %llu",
        static_cast<unsigned long long> (m->status_counts[0]), static_cast<unsigned long long> (m->status_counts[1]),
        static_cast<unsigned long long> (m->status_counts[2]), static_cast<unsigned long long> (m->status_counts[3]),
        static_cast<unsigned long long> (m->status_counts[4]), static_cast<unsigned long long> (m->skipped_non_finite));
  }
  const Measurement* acc = series.withAccuracy ();
  if (acc && acc->diagonal > 0.0)
    std::printf ("; max distance %.3f (1e-4 diag)", acc->max_distance / (distance_unit * acc->diagonal));
  for (const auto& run : series.runs)
    if (run.message[0])
    {
      std::printf ("; %s", run.message);
      break;
    }
  std::printf ("\n");
}

/** \brief The checks' lines of one dataset: each check's output against PCL's default. */
void
printChecks (Dataset dataset, Results& results)
{
  const Measurement* reference = results.series[Key{dataset, Method::PclDefault, 1}].firstOk ();
  for (const Method method : check_methods)
  {
    const Measurement* check = results.series[Key{dataset, method, 1}].firstOk ();
    if (!check || !reference)
    {
      std::printf ("- %s check, %s: not available\n", datasetName (dataset), methodName (method));
      continue;
    }
    const bool same_count = check->output_points == reference->output_points;
    const bool same_bytes = same_count && check->ordered_hash == reference->ordered_hash;
    const bool same_set = same_count && check->unordered_hash == reference->unordered_hash;
    const char* verdict = same_bytes ? "bytes identical to"
                          : same_set ? "the same points, in another order, as"
                                     : "DIFFERENT from";
    const char* meaning = "";
    if (method == Method::CheckSqrGauss)
      meaning = same_bytes ? "PCL 1.13 ignores setSqrGaussParam: the class cannot use the h^2 kernel"
                           : "setSqrGaussParam does change PCL's output";
    else
      meaning = same_bytes ? "the equal-kernel row's loop runs PCL's fit exactly as the class does"
                           : "the equal-kernel row's loop does NOT reproduce the class: its row is suspect";
    std::printf ("- %s check, %s (1T, %.3f s): output %s pcl::MovingLeastSquares' default: %s\n", datasetName (dataset),
                 methodName (method), check->seconds, verdict, meaning);
  }
}

/** \brief The details: per dataset, its input, every series and the checks. */
void
printDetails (Results& results)
{
  std::printf ("\n### Details\n\n");
  for (const Dataset dataset : results.datasets)
  {
    if (!results.inputs.count (dataset))
      continue;
    const Measurement& input = results.inputs[dataset];
    std::printf ("- %s input: baseline RSS %s MiB", datasetName (dataset), formatMiB (input.baseline_rss_kib).c_str ());
    if (input.has_accuracy && input.diagonal > 0.0)
      std::printf (", max distance %.3f (1e-4 diag)", input.max_distance / (distance_unit * input.diagonal));
    std::printf ("%s%s\n", input.message[0] ? "; " : "", input.message);
    for (const Method method : timed_methods)
      for (const unsigned int threads : thread_counts)
        printSeriesDetails (dataset, method, threads, results.series[Key{dataset, method, threads}]);
    printChecks (dataset, results);
  }
}

} // namespace

int
main (int argc, char** argv)
{
  if (pcl::console::find_switch (argc, argv, "-h") || pcl::console::find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return EXIT_SUCCESS;
  }
  Options options;
  if (!parseOptions (argc, argv, options))
    return EXIT_FAILURE;
  if (options.bunny && !std::ifstream (bunnyCloudPath (options)).good ())
  {
    pcl::console::print_error ("Cannot read %s (set --data-dir).\n", bunnyCloudPath (options).c_str ());
    return EXIT_FAILURE;
  }

  const std::string load_at_start = readLoadAverage ();
  const auto wall_start = std::chrono::steady_clock::now ();
  Results results = runAll (options);
  const double wall_seconds = std::chrono::duration<double> (std::chrono::steady_clock::now () - wall_start).count ();
  const std::string load_at_end = readLoadAverage ();

  printSetup (options, results, commandLine (argc, argv), load_at_start, load_at_end);
  printSummary (results);
  printDetails (results);
  std::printf ("\nTotal wall time of the benchmark: %.1f s\n", wall_seconds);
  return results.any_failure ? EXIT_FAILURE : EXIT_SUCCESS;
}
