// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/weight_kernel.h>
#include <pcl_ppss/mls/local_polynomial.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <cmath>

namespace pcl_ppss {
namespace mls {
namespace {

// Below this reciprocal condition number the normal equations are solved by QR instead of LDLT.
constexpr double ldlt_rcond_limit = 1e-10;
// Relative pivot threshold under which QR declares the design rank-deficient.
constexpr double qr_rank_threshold = 1e-9;

// Bounded-size coefficients: the common path never touches the heap.
using CoefficientVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, LocalPolynomial::max_coefficients, 1>;

/** \brief The monomials 1, x, y, x^2, xy, y^2, ... of degree <= m at (x, y). */
int
monomials (double x, double y, int degree, double* out)
{
  int k = 0;
  double x_power[LocalPolynomial::max_degree + 1];
  double y_power[LocalPolynomial::max_degree + 1];
  x_power[0] = y_power[0] = 1.0;
  for (int i = 1; i <= degree; ++i)
  {
    x_power[i] = x_power[i - 1] * x;
    y_power[i] = y_power[i - 1] * y;
  }
  for (int total = 0; total <= degree; ++total)
    for (int j = 0; j <= total; ++j) // x^(total-j) y^j
      out[k++] = x_power[total - j] * y_power[j];
  return k;
}

/** \brief Frame coordinates (x, y, f) of the neighbours about q, scaled by 1/h, and their weights. */
void
localSamples (const ReferencePlane& plane, const Neighbourhood& neighbours, double h, WeightKernel kernel,
              std::vector<Eigen::Vector4d>& samples)
{
  const double inv_h = 1.0 / h;
  samples.resize (neighbours.size ());
  for (std::size_t i = 0; i < neighbours.size (); ++i)
  {
    const Eigen::Vector3d v = (neighbours.positions[i] - plane.q) * inv_h;
    const Eigen::Vector3d l = plane.frame.toLocal (v);
    samples[i] = Eigen::Vector4d (l.x (), l.y (), l.z (), kernelWeight (kernel, v.squaredNorm ()));
  }
}

/** \brief LDLT of normal equations whose lower triangle is filled; false when ill-conditioned. */
template <int Count>
bool
solveLower (Eigen::Matrix<double, Count, Count>& gram, const Eigen::Matrix<double, Count, 1>& rhs,
            CoefficientVector& coefficients)
{
  if (!(gram (0, 0) > 0.0))
    return false;
  Eigen::LDLT<Eigen::Matrix<double, Count, Count>> ldlt (gram);
  // LDLT quietly zeroes the unknowns of a zero pivot; a tiny pivot sends the fit to QR instead.
  const Eigen::Matrix<double, Count, 1> pivots = ldlt.vectorD ().cwiseAbs ();
  if (ldlt.info () != Eigen::Success || !ldlt.isPositive () ||
      !(pivots.minCoeff () > ldlt_rcond_limit * pivots.maxCoeff ()) || !(ldlt.rcond () > ldlt_rcond_limit))
    return false;
  coefficients = ldlt.solve (rhs);
  return coefficients.allFinite ();
}

/** \brief The normal equations of one degree, with \a Count coefficients known at compile time
 * (so the accumulation unrolls), solved by LDLT; false when they are ill-conditioned. */
template <int Count>
bool
solveNormalEquations (const std::vector<Eigen::Vector4d>& samples, int degree, CoefficientVector& coefficients)
{
  using Matrix = Eigen::Matrix<double, Count, Count>;
  using Vector = Eigen::Matrix<double, Count, 1>;
  Matrix gram = Matrix::Zero ();
  Vector rhs = Vector::Zero ();
  double basis[LocalPolynomial::max_coefficients];
  for (const auto& s : samples)
  {
    monomials (s[0], s[1], degree, basis);
    const Eigen::Map<const Vector> b (basis);
    const Vector wb = s[3] * b;
    gram.noalias () += wb * b.transpose (); // fixed size, unrolled; LDLT reads the lower triangle
    rhs.noalias () += s[2] * wb;
  }
  return solveLower<Count> (gram, rhs, coefficients);
}

/** \brief Least squares of the weighted design matrix itself by column-pivoting QR (its condition
 * is not squared as the normal equations' is); false when it is rank-deficient. */
bool
solveByQR (const std::vector<Eigen::Vector4d>& samples, int degree, CoefficientVector& coefficients)
{
  const int count = MLSParameters::coefficientCount (degree);
  Eigen::MatrixXd design (samples.size (), count);
  Eigen::VectorXd target (samples.size ());
  double basis[LocalPolynomial::max_coefficients];
  for (std::size_t i = 0; i < samples.size (); ++i)
  {
    const double sw = std::sqrt (samples[i][3]);
    monomials (samples[i][0], samples[i][1], degree, basis);
    for (int k = 0; k < count; ++k)
      design (static_cast<Eigen::Index> (i), k) = sw * basis[k];
    target[static_cast<Eigen::Index> (i)] = sw * samples[i][2];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr (design);
  qr.setThreshold (qr_rank_threshold);
  if (qr.rank () < count)
    return false;
  coefficients = qr.solve (target);
  return coefficients.allFinite ();
}

/** \brief The quadratic fit (the default degree) for the compact kernel: the normal equations'
 * lower triangle summed over two lanes of neighbours, each lane every other neighbour (the order of
 * every sum is fixed by the neighbourhood). False when they are ill-conditioned (the general path
 * then decides, by QR or a lower degree). */
bool
compactQuadraticFit (const ReferencePlane& plane, const Neighbourhood& neighbours, double h,
                     CoefficientVector& coefficients)
{
  using Lanes = Eigen::Array2d;
  constexpr int count = 6; // 1, x, y, x^2, xy, y^2
  Lanes gram[count][count], rhs[count];
  for (int i = 0; i < count; ++i)
  {
    rhs[i] = Lanes::Zero ();
    for (int j = 0; j <= i; ++j)
      gram[i][j] = Lanes::Zero ();
  }
  const double inv_h = 1.0 / h;
  const LocalFrame& f = plane.frame;
  const std::size_t n = neighbours.size ();
  for (std::size_t k = 0; k < n; k += 2)
  {
    const Eigen::Vector3d v0 = (neighbours.positions[k] - plane.q) * inv_h;
    const Eigen::Vector3d v1 = k + 1 < n ? Eigen::Vector3d ((neighbours.positions[k + 1] - plane.q) * inv_h)
                                         : Eigen::Vector3d::Constant (2.0 * compact_support); // weight 0
    const Lanes vx (v0.x (), v1.x ()), vy (v0.y (), v1.y ()), vz (v0.z (), v1.z ());
    const Lanes x = f.e1.x () * vx + f.e1.y () * vy + f.e1.z () * vz;
    const Lanes y = f.e2.x () * vx + f.e2.y () * vy + f.e2.z () * vz;
    const Lanes z = f.n.x () * vx + f.n.y () * vy + f.n.z () * vz;
    const Lanes s = vx * vx + vy * vy + vz * vz;
    const Lanes w = compactWeightOf<Lanes> (s);
    const Lanes b[count] = {Lanes::Ones (), x, y, x * x, x * y, y * y};
    for (int i = 0; i < count; ++i)
    {
      const Lanes wb = w * b[i];
      rhs[i] += z * wb;
      for (int j = 0; j <= i; ++j)
        gram[i][j] += wb * b[j];
    }
  }
  Eigen::Matrix<double, count, count> g;
  Eigen::Matrix<double, count, 1> r;
  for (int i = 0; i < count; ++i)
  {
    r[i] = rhs[i][0] + rhs[i][1];
    for (int j = 0; j <= i; ++j)
      g (i, j) = g (j, i) = gram[i][j][0] + gram[i][j][1];
  }
  return solveLower<count> (g, r, coefficients);
}

/** \brief Weighted least squares of one degree: LDLT, or QR when that is ill-conditioned. */
bool
solveDegree (const std::vector<Eigen::Vector4d>& samples, int degree, CoefficientVector& coefficients)
{
  bool solved = false;
  switch (degree)
  {
  case 0:
    solved = solveNormalEquations<1> (samples, degree, coefficients);
    break;
  case 1:
    solved = solveNormalEquations<3> (samples, degree, coefficients);
    break;
  case 2:
    solved = solveNormalEquations<6> (samples, degree, coefficients);
    break;
  case 3:
    solved = solveNormalEquations<10> (samples, degree, coefficients);
    break;
  default:
    solved = solveNormalEquations<15> (samples, degree, coefficients);
    break;
  }
  return solved || solveByQR (samples, degree, coefficients);
}

/** \brief The fit of \a degree with its coefficients, Ok or ReducedDegree against \a requested. */
PolynomialFit&
finishFit (PolynomialFit& fit, const CoefficientVector& coefficients, int degree, int requested)
{
  fit.polynomial.degree = degree;
  fit.polynomial.coefficients.setZero ();
  fit.polynomial.coefficients.head (coefficients.size ()) = coefficients;
  fit.status = degree == requested ? FitStatus::Ok : FitStatus::ReducedDegree;
  return fit;
}

} // namespace

double
LocalPolynomial::evaluate (double x, double y) const
{
  double basis[max_coefficients];
  const int count = monomials (x, y, degree, basis);
  double value = 0.0;
  for (int k = 0; k < count; ++k)
    value += coefficients[k] * basis[k];
  return value;
}

Eigen::Matrix2d
LocalPolynomial::hessianAtOrigin () const
{
  // g = c0 + c1 x + c2 y + c3 x^2 + c4 xy + c5 y^2 + ...; scaled coordinates, so divide by h.
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero ();
  if (degree >= 2)
  {
    hessian (0, 0) = 2.0 * coefficients[3];
    hessian (0, 1) = hessian (1, 0) = coefficients[4];
    hessian (1, 1) = 2.0 * coefficients[5];
  }
  return hessian / scale;
}

PolynomialFit
fitLocalPolynomial (const ReferencePlane& plane, const Neighbourhood& neighbours, const MLSParameters& params)
{
  PolynomialFit fit;
  fit.polynomial.scale = params.h;
  if (neighbours.empty () || !(params.h > 0.0))
    return fit; // NoNeighbours
  thread_local std::vector<Eigen::Vector4d> samples;

  const int requested = std::clamp (params.order, 1, LocalPolynomial::max_degree);
  int degree = requested;
  // Too few neighbours for the requested degree: the highest degree they support.
  while (degree > 0 && static_cast<int> (neighbours.size ()) < MLSParameters::minimumNeighbours (degree))
    --degree;
  CoefficientVector coefficients;
  if (degree == 2 && params.kernel == WeightKernel::Compact &&
      compactQuadraticFit (plane, neighbours, params.h, coefficients))
    return finishFit (fit, coefficients, degree, requested);
  localSamples (plane, neighbours, params.h, params.kernel, samples);
  for (; degree >= 0; --degree)
  {
    if (solveDegree (samples, degree, coefficients))
      break;
  }
  if (degree < 0)
  {
    // Every weight underflowed: no fit at all (cannot happen for neighbours within the cutoff).
    fit.status = FitStatus::NoNeighbours;
    return fit;
  }
  return finishFit (fit, coefficients, degree, requested);
}

} // namespace mls
} // namespace pcl_ppss
