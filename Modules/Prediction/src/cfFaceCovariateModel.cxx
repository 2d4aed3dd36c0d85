#include "cfFaceCovariateModel.h"

#include "cfMacro.h"
#include "cfParallelLinearAlgebra.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

namespace cf
{
namespace
{
/** The mean and the sample standard deviation (0 for one value) of `v`. */
std::pair<double, double>
MeanAndStandardDeviation(const std::vector<double> & v)
{
  const Eigen::Map<const Eigen::VectorXd> values(v.data(), static_cast<Eigen::Index>(v.size()));
  const double                            mean = values.mean();
  return { mean, v.size() > 1 ? std::sqrt((values.array() - mean).square().sum() / (v.size() - 1.0)) : 0.0 };
}
} // namespace

FaceCovariateModel
FaceCovariateModel::Estimate(const ShapeModel & model, const std::vector<FaceCovariateValues> & subjects,
                             const FaceCovariateDesign & design)
{
  const Eigen::MatrixXd Y = model.GetTrainingCoordinates(); // m×n
  const Eigen::Index    n = Y.cols();
  if (n == 0)
  {
    cfThrowMacro("covariate model: the shape model has no training scores");
  }
  if (static_cast<Eigen::Index>(subjects.size()) != n)
  {
    cfThrowMacro("covariate model: covariates of " << subjects.size() << " subjects for a model of " << n);
  }
  if (design.Degree < 1 || design.Degree > FaceCovariateDesign::MaximumDegree || !std::isfinite(design.NoiseVariance) ||
      design.NoiseVariance < 0.0)
  {
    cfThrowMacro("covariate model: degree " << design.Degree << " (1 to " << FaceCovariateDesign::MaximumDegree
                                            << ") and noise variance " << design.NoiseVariance << " (at least 0)");
  }
  FaceCovariateModel    out;
  std::ostringstream    note;
  std::vector<double>   mean, scale, low, high;
  std::vector<unsigned> index;
  for (unsigned c = 0; c < NumberOfFaceCovariates; ++c)
  {
    const auto          covariate = static_cast<FaceCovariate>(c);
    std::vector<double> v;
    for (const auto & s : subjects)
    {
      if (s.IsKnown(covariate))
      {
        v.push_back(s.Get(covariate));
      }
    }
    if (v.empty())
    {
      continue;
    }
    const auto [mu, sd] = MeanAndStandardDeviation(v);
    if (v.size() < MinimumNumberOfSubjects || !(sd > 1e-9 * std::max(1.0, std::abs(mu))))
    {
      note << (note.tellp() > 0 ? "; " : "") << FaceCovariateName(covariate) << " left out ("
           << (v.size() < MinimumNumberOfSubjects ? std::to_string(v.size()) + " subject(s) with a value, at least " +
                                                      std::to_string(MinimumNumberOfSubjects) + " needed"
                                                  : std::string("the same value for every subject"))
           << ")";
      continue;
    }
    out.Names.emplace_back(FaceCovariateName(covariate));
    index.push_back(c);
    mean.push_back(mu);
    scale.push_back(sd);
    low.push_back(*std::min_element(v.begin(), v.end()));
    high.push_back(*std::max_element(v.begin(), v.end()));
  }
  out.NoiseVariance = design.NoiseVariance;
  const Eigen::Index q = static_cast<Eigen::Index>(index.size());
  const auto         vec = [](const std::vector<double> & v) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  out.Mean = vec(mean);
  out.Scale = vec(scale);
  out.Minimum = vec(low);
  out.Maximum = vec(high);
  const auto value = [&](Eigen::Index i, Eigen::Index covariate) {
    return subjects[static_cast<size_t>(i)].Get(static_cast<FaceCovariate>(index[static_cast<size_t>(covariate)]));
  };
  out.Terms = LinearTerms(q);
  if (design.Degree >= 2)
  {
    // Sex is a dichotomy (its square is constant); age and BMI act on the soft tissue non-linearly (ageing speeds
    // up after middle age, the tissue thickens faster at high BMI): their squares are terms of their own.
    for (Eigen::Index c = 0; c < q; ++c)
    {
      if (static_cast<FaceCovariate>(index[static_cast<size_t>(c)]) == FaceCovariate::Sex)
      {
        continue;
      }
      Term                square{ c, 2, 0.0, 1.0 };
      std::vector<double> v;
      for (Eigen::Index i = 0; i < n; ++i)
      {
        if (std::isfinite(value(i, c)))
        {
          v.push_back(out.TermValue(square, value(i, c)));
        }
      }
      if (v.size() < MinimumNumberOfSubjectsForSquare)
      {
        // The covariate stays in, linearly.
        note << (note.tellp() > 0 ? "; " : "") << out.Names[static_cast<size_t>(c)] << "² left out (" << v.size()
             << " subject(s) with a value, at least " << MinimumNumberOfSubjectsForSquare
             << " needed for a square): linear in " << out.Names[static_cast<size_t>(c)];
        continue;
      }
      std::tie(square.Mean, square.Scale) = MeanAndStandardDeviation(v);
      if (square.Scale > 1e-9) // two values of equal count square to a constant
      {
        out.Terms.push_back(square);
      }
    }
  }
  out.m_Note = note.str();
  const Eigen::Index p = static_cast<Eigen::Index>(out.Terms.size());
  out.SubjectValues = Eigen::MatrixXd::Constant(p, n, std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index j = 0; j < p; ++j)
  {
    for (Eigen::Index i = 0; i < n; ++i)
    {
      const double v = value(i, out.Terms[static_cast<size_t>(j)].Covariate);
      if (std::isfinite(v))
      {
        out.SubjectValues(j, i) = out.TermValue(out.Terms[static_cast<size_t>(j)], v);
      }
    }
  }
  // Pairwise-complete moments: each covariance from the subjects that have both values, centred on them.
  const Eigen::MatrixXd & Z = out.SubjectValues;
  out.Covariance = Eigen::MatrixXd::Identity(p, p);
  for (Eigen::Index a = 0; a < p; ++a)
  {
    for (Eigen::Index b = 0; b < a; ++b)
    {
      std::vector<Eigen::Index> both;
      for (Eigen::Index i = 0; i < n; ++i)
      {
        if (std::isfinite(Z(a, i)) && std::isfinite(Z(b, i)))
        {
          both.push_back(i);
        }
      }
      double r = 0.0;
      if (both.size() >= 3)
      {
        double ma = 0, mb = 0;
        for (const auto i : both)
        {
          ma += Z(a, i) / both.size();
          mb += Z(b, i) / both.size();
        }
        double sab = 0, saa = 0, sbb = 0;
        for (const auto i : both)
        {
          sab += (Z(a, i) - ma) * (Z(b, i) - mb);
          saa += (Z(a, i) - ma) * (Z(a, i) - ma);
          sbb += (Z(b, i) - mb) * (Z(b, i) - mb);
        }
        r = saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0; // a correlation: Σ_z stays a correlation matrix
      }
      out.Covariance(a, b) = out.Covariance(b, a) = r;
    }
  }
  out.ShapeCovariance = Eigen::MatrixXd::Zero(Y.rows(), p);
  for (Eigen::Index j = 0; j < p; ++j)
  {
    std::vector<Eigen::Index> known;
    for (Eigen::Index i = 0; i < n; ++i)
    {
      if (std::isfinite(Z(j, i)))
      {
        known.push_back(i);
      }
    }
    Eigen::VectorXd ym = Eigen::VectorXd::Zero(Y.rows());
    double          zm = 0.0;
    for (const auto i : known)
    {
      ym += Y.col(i) / static_cast<double>(known.size());
      zm += Z(j, i) / static_cast<double>(known.size());
    }
    for (const auto i : known)
    {
      out.ShapeCovariance.col(j) += (Y.col(i) - ym) * (Z(j, i) - zm) / (known.size() - 1.0);
    }
  }
  return out;
}

bool
FaceCovariateModel::Has(const std::string & name) const
{
  return std::find(Names.begin(), Names.end(), name) != Names.end();
}

std::vector<FaceCovariateModel::Term>
FaceCovariateModel::LinearTerms(Eigen::Index numberOfCovariates)
{
  std::vector<Term> terms;
  for (Eigen::Index c = 0; c < numberOfCovariates; ++c)
  {
    terms.push_back({ c, 1, 0.0, 1.0 });
  }
  return terms;
}

unsigned
FaceCovariateModel::GetDegree() const
{
  unsigned degree = 1;
  for (const auto & t : Terms)
  {
    degree = std::max(degree, t.Power);
  }
  return degree;
}

double
FaceCovariateModel::TermValue(const Term & term, double value) const
{
  const double z = this->Standardise(term.Covariate, value);
  if (term.Power == 1)
  {
    return z;
  }
  // The square inside the training range, its tangent outside: a quadratic fitted to the training subjects is not
  // trusted to keep curving beyond them.
  const double low = this->Standardise(term.Covariate, Minimum[term.Covariate]);
  const double high = this->Standardise(term.Covariate, Maximum[term.Covariate]);
  const double edge = std::clamp(z, low, high);
  return (edge * edge + 2.0 * edge * (z - edge) - term.Mean) / term.Scale;
}

void
FaceCovariateModel::Validate(const ShapeModel & model) const
{
  const Eigen::Index    q = static_cast<Eigen::Index>(Names.size());
  std::set<std::string> seen;
  for (const auto & name : Names)
  {
    FaceCovariateFromName(name);
    if (!seen.insert(name).second)
    {
      cfThrowMacro("covariate model: covariate " << name << " named twice");
    }
  }
  const Eigen::Index p = static_cast<Eigen::Index>(Terms.size());
  if (Mean.size() != q || Scale.size() != q || Minimum.size() != q || Maximum.size() != q || Covariance.rows() != p ||
      Covariance.cols() != p || ShapeCovariance.cols() != p || ShapeCovariance.rows() != model.GetNumberOfModes() ||
      SubjectValues.rows() != p || SubjectValues.cols() != model.GetScores().cols())
  {
    cfThrowMacro("covariate model: sizes do not match "
                 << q << " covariate(s), " << p << " terms, " << model.GetNumberOfModes() << " modes and "
                 << model.GetScores().cols() << " subjects (shape covariance " << ShapeCovariance.rows() << " x "
                 << ShapeCovariance.cols() << ", subject values " << SubjectValues.rows() << " x "
                 << SubjectValues.cols() << ")");
  }
  if (!Mean.allFinite() || !Scale.allFinite() || !Minimum.allFinite() || !Maximum.allFinite() ||
      !Covariance.allFinite() || !ShapeCovariance.allFinite() || !std::isfinite(NoiseVariance) || NoiseVariance < 0.0 ||
      (q > 0 && !(Scale.minCoeff() > 0.0)) || (q > 0 && !(Minimum.array() <= Maximum.array()).all()))
  {
    cfThrowMacro("covariate model: a value is not finite, a scale not positive, a range reversed or the noise "
                 "variance negative");
  }
  std::set<std::pair<Eigen::Index, unsigned>> terms;
  for (Eigen::Index j = 0; j < p; ++j)
  {
    const Term & t = Terms[static_cast<size_t>(j)];
    const bool   inPlace = j < q ? (t.Covariate == j && t.Power == 1 && t.Mean == 0.0 && t.Scale == 1.0)
                                 : (t.Covariate >= 0 && t.Covariate < q && t.Power == 2);
    if (!inPlace || !std::isfinite(t.Mean) || !(t.Scale > 0.0) || !std::isfinite(t.Scale) ||
        !terms.insert({ t.Covariate, t.Power }).second)
    {
      cfThrowMacro("covariate model: term " << j << " (covariate " << t.Covariate << ", power " << t.Power
                                            << ") is not one of the linear terms of the " << q
                                            << " covariates in order followed by squares");
    }
  }
  if (p > 0 &&
      ((Covariance - Covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 ||
       (Covariance.diagonal().array() - 1.0).abs().maxCoeff() > 1e-9 || Covariance.cwiseAbs().maxCoeff() > 1.0 + 1e-9))
  {
    cfThrowMacro("covariate model: the covariates' covariance is not a correlation matrix");
  }
}

void
FaceCovariateModel::RequireCovariates(const FaceCovariateValues & known) const
{
  std::vector<std::string> missing;
  for (const auto & name : known.KnownNames())
  {
    if (!this->Has(name))
    {
      missing.push_back(name);
    }
  }
  if (missing.empty())
  {
    return;
  }
  std::ostringstream os;
  for (size_t i = 0; i < missing.size(); ++i)
  {
    os << (i ? ", " : "") << missing[i];
  }
  if (Names.empty())
  {
    cfThrowMacro("the model has no covariates (it was built without them: BuildCraniofacialModel --covariates); "
                 "cannot use "
                 << os.str());
  }
  std::ostringstream has;
  for (size_t i = 0; i < Names.size(); ++i)
  {
    has << (i ? ", " : "") << Names[i];
  }
  cfThrowMacro("the model was built without " << os.str() << " (it has " << has.str() << ")");
}

std::vector<std::string>
FaceCovariateModel::RangeWarnings(const FaceCovariateValues & known) const
{
  std::vector<std::string> warnings;
  for (size_t j = 0; j < Names.size(); ++j)
  {
    const double v = known.Get(FaceCovariateFromName(Names[j]));
    const auto   e = static_cast<Eigen::Index>(j);
    if (std::isfinite(v) && (v < Minimum[e] || v > Maximum[e]))
    {
      std::ostringstream os;
      os << Names[j] << ' ' << v << " is outside the model's training range " << Minimum[e] << " to " << Maximum[e]
         << ": the prediction extrapolates the linear relation";
      warnings.push_back(os.str());
    }
  }
  return warnings;
}

namespace
{
/** E[y | z_S] = C_S A⁻¹ z_S and the matrix C_S A⁻¹ C_Sᵀ it removes from the covariance, for the rows `rows` of y. */
void
ConditionalMoments(const FaceCovariateModel & cm, const std::vector<Eigen::Index> & known, const Eigen::VectorXd & zS,
                   Eigen::Index modes, Eigen::VectorXd * mean, Eigen::MatrixXd * removed)
{
  const Eigen::Index s = static_cast<Eigen::Index>(known.size());
  Eigen::MatrixXd    A(s, s), CS(modes, s);
  for (Eigen::Index a = 0; a < s; ++a)
  {
    CS.col(a) = cm.ShapeCovariance.col(known[a]).head(modes);
    for (Eigen::Index b = 0; b < s; ++b)
    {
      A(a, b) = cm.Covariance(known[a], known[b]) + (a == b ? cm.NoiseVariance : 0.0);
    }
  }
  // A pseudo-inverse: covariates that the training subjects make (nearly) a linear function of each other (e.g. age
  // and BMI rising together in a small cohort) carry one piece of information, not two whose difference the
  // inverse would amplify without bound.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const double                                         largest = eig.eigenvalues().maxCoeff();
  Eigen::VectorXd                                      inverse = Eigen::VectorXd::Zero(s);
  for (Eigen::Index j = 0; j < s; ++j)
  {
    const double l = eig.eigenvalues()[j];
    inverse[j] = l > 1e-3 * largest && l > 0.0 ? 1.0 / l : 0.0;
  }
  const Eigen::MatrixXd Ainv = eig.eigenvectors() * inverse.asDiagonal() * eig.eigenvectors().transpose();
  if (mean != nullptr)
  {
    *mean = CS * (Ainv * zS);
  }
  if (removed != nullptr)
  {
    *removed = CS * Ainv * CS.transpose();
  }
}
ShapeModel::IndexType
ModesUsed(const ShapeModel & model, ShapeModel::IndexType numberOfModes)
{
  const auto m = model.GetNumberOfModes();
  return (numberOfModes <= 0 || numberOfModes > m) ? m : numberOfModes;
}
} // namespace

Eigen::VectorXd
FaceCovariateModel::KnownTerms(const FaceCovariateValues & known, std::vector<Eigen::Index> & indices) const
{
  this->RequireCovariates(known);
  std::vector<double> t;
  indices.clear();
  for (size_t j = 0; j < Terms.size(); ++j)
  {
    const double v = known.Get(FaceCovariateFromName(Names[static_cast<size_t>(Terms[j].Covariate)]));
    if (std::isfinite(v))
    {
      indices.push_back(static_cast<Eigen::Index>(j));
      t.push_back(this->TermValue(Terms[j], v));
    }
  }
  return Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
}

Eigen::VectorXd
FaceCovariateModel::ModeShift(const FaceCovariateValues & known, IndexType modes, std::vector<Eigen::Index> & S,
                              Eigen::MatrixXd * removed) const
{
  const Eigen::VectorXd tS = this->KnownTerms(known, S);
  Eigen::VectorXd       shift = Eigen::VectorXd::Zero(modes);
  if (!S.empty())
  {
    ConditionalMoments(*this, S, tS, modes, &shift, removed);
  }
  return shift;
}

Eigen::VectorXd
FaceCovariateModel::ConditionalMean(const ShapeModel & model, const FaceCovariateValues & known,
                                    IndexType numberOfModes) const
{
  const IndexType           k = ModesUsed(model, numberOfModes);
  std::vector<Eigen::Index> S;
  const Eigen::VectorXd     shift = this->ModeShift(known, k, S, nullptr);
  return S.empty() ? Eigen::VectorXd(model.GetMean())
                   : Eigen::VectorXd(model.GetMean() + model.GetBasis().leftCols(k) * shift);
}

FaceCovariateModel::ConditionalModes
FaceCovariateModel::ConditionModes(const ShapeModel & model, const FaceCovariateValues & known,
                                   IndexType numberOfModes) const
{
  const IndexType           k = ModesUsed(model, numberOfModes);
  std::vector<Eigen::Index> S;
  Eigen::MatrixXd           removed;
  this->ModeShift(known, k, S, &removed);
  ConditionalModes      out;
  const Eigen::VectorXd d2 = model.GetVariance().head(k);
  const Eigen::MatrixXd Y =
    model.GetScores().cols() > 0 ? model.GetTrainingCoordinates().topRows(k) : Eigen::MatrixXd();
  if (S.empty())
  {
    out.Rotation = Eigen::MatrixXd::Identity(k, k);
    out.Variance = d2;
    out.TrainingCoordinates = Y;
    return out;
  }
  const Eigen::MatrixXd                                cov = Eigen::MatrixXd(d2.asDiagonal()) - removed;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (cov + cov.transpose()));
  // Decreasing variances; directions the covariates determine (no variance left) are not modes.
  const double              floor = 1e-10 * std::max(d2.maxCoeff(), 0.0);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = k - 1; j >= 0; --j)
  {
    if (eig.eigenvalues()[j] > floor)
    {
      keep.push_back(j);
    }
  }
  const Eigen::Index kept = static_cast<Eigen::Index>(keep.size());
  out.Rotation.resize(k, kept);
  out.Variance.resize(kept);
  for (Eigen::Index j = 0; j < kept; ++j)
  {
    out.Rotation.col(j) = eig.eigenvectors().col(keep[j]);
    out.Variance[j] = eig.eigenvalues()[keep[j]];
  }
  if (Y.cols() > 0)
  {
    out.TrainingCoordinates.resize(kept, Y.cols());
    for (Eigen::Index i = 0; i < Y.cols(); ++i)
    {
      std::vector<Eigen::Index> own;
      std::vector<double>       z;
      for (const auto j : S)
      {
        if (std::isfinite(SubjectValues(j, i)))
        {
          own.push_back(j);
          z.push_back(SubjectValues(j, i));
        }
      }
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(k);
      if (!own.empty())
      {
        ConditionalMoments(*this,
                           own,
                           Eigen::Map<const Eigen::VectorXd>(z.data(), static_cast<Eigen::Index>(z.size())),
                           k,
                           &mean,
                           nullptr);
      }
      out.TrainingCoordinates.col(i) = out.Rotation.transpose() * (Y.col(i) - mean);
    }
  }
  std::ostringstream given;
  for (const auto j : S)
  {
    const Term & t = Terms[static_cast<size_t>(j)];
    if (t.Power == 1)
    {
      const auto & name = Names[static_cast<size_t>(t.Covariate)];
      given << (given.tellp() > 0 ? "," : "") << name << '=' << known.Get(FaceCovariateFromName(name));
    }
  }
  out.Given = given.str();
  return out;
}

ShapeModel::Pointer
FaceCovariateModel::Condition(const ShapeModel & model, const FaceCovariateValues & known,
                              IndexType numberOfModes) const
{
  const IndexType k = ModesUsed(model, numberOfModes);
  if (known.Empty())
  {
    return model.CreateTruncated(k);
  }
  const ConditionalModes c = this->ConditionModes(model, known, k);
  auto                   out = ShapeModel::New();
  out->SetParameters(model.GetRepresenter(),
                     this->ConditionalMean(model, known, k),
                     MultiplyByRowBlocks(model.GetBasis().leftCols(k), c.Rotation),
                     c.Variance,
                     model.GetNoiseVariance());
  if (c.TrainingCoordinates.cols() > 0)
  {
    // In statismo's score convention α = d/(d² + σ²)·y.
    Eigen::MatrixXd scores = c.TrainingCoordinates;
    for (Eigen::Index j = 0; j < scores.rows(); ++j)
    {
      scores.row(j) *= std::sqrt(c.Variance[j]) / (c.Variance[j] + model.GetNoiseVariance());
    }
    out->SetScores(scores, model.GetSubjectNames());
  }
  out->SetLandmarks(model.GetLandmarks());
  auto parameters = model.GetBuilderParameters();
  parameters["conditionedOnCovariates"] = c.Given;
  out->SetBuilderInfo(model.GetBuilderName(), parameters, model.GetBuildTime());
  return out;
}

std::ostream &
operator<<(std::ostream & os, const FaceCovariateModel & model)
{
  if (model.Names.empty())
  {
    return os << "no covariates";
  }
  for (size_t j = 0; j < model.Names.size(); ++j)
  {
    const auto e = static_cast<Eigen::Index>(j);
    os << (j ? ", " : "") << model.Names[j] << " mean " << model.Mean[e] << " sd " << model.Scale[e] << " range "
       << model.Minimum[e] << "-" << model.Maximum[e];
  }
  return os << "; degree " << model.GetDegree() << ", noise variance " << model.NoiseVariance;
}
} // namespace cf
