#include "cfGeneralizedProcrustesFilter.h"

#include "cfMacro.h"
#include "cfParallelFor.h"
#include "cfParallelLinearAlgebra.h"

#include <Eigen/Geometry>

#include <cmath>

namespace cf
{
namespace
{
using Points3 = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/** The similarity (`scaling`) or rigid transform taking the points `use` of `from` onto the same points of `to`
 * (Umeyama's least squares). */
template <typename TFrom>
Eigen::Matrix4d
AlignPoints(const TFrom & from, const Points3 & to, const ShapeRepresenter::ValidityType & use, bool scaling)
{
  Points3 src(3, use.count()), dst(3, use.count());
  for (Eigen::Index i = 0, c = 0; i < use.size(); ++i)
  {
    if (use[i])
    {
      src.col(c) = from.col(i);
      dst.col(c) = to.col(i);
      ++c;
    }
  }
  return Eigen::umeyama(src, dst, scaling);
}

void
Decompose(const Eigen::Matrix4d & T, GeneralizedProcrustesFilter::SimilarityTransform & out)
{
  const Eigen::Matrix3d A = T.topLeftCorner<3, 3>();
  out.Scale = std::cbrt(A.determinant());
  out.Rotation = A / out.Scale;
  out.Translation = T.topRightCorner<3, 1>();
}
} // namespace

Eigen::Matrix4d
GeneralizedProcrustesFilter::SimilarityTransform::GetMatrix() const
{
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Scale * Rotation;
  T.topRightCorner<3, 1>() = Translation;
  return T;
}

GeneralizedProcrustesFilter::GeneralizedProcrustesFilter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(1);
  this->SetNthOutput(0, this->MakeOutput(0));
}

void
GeneralizedProcrustesFilter::SetInput(const ShapeSampleSet * samples)
{
  this->SetNthInput(0, const_cast<ShapeSampleSet *>(samples));
}

const ShapeSampleSet *
GeneralizedProcrustesFilter::GetInput() const
{
  return dynamic_cast<const ShapeSampleSet *>(this->GetPrimaryInput());
}

ShapeSampleSet *
GeneralizedProcrustesFilter::GetOutput()
{
  return dynamic_cast<ShapeSampleSet *>(this->GetPrimaryOutput());
}

itk::DataObject::Pointer
GeneralizedProcrustesFilter::MakeOutput(DataObjectPointerArraySizeType)
{
  return ShapeSampleSet::New().GetPointer();
}

void
GeneralizedProcrustesFilter::SetAlignmentSegments(const std::vector<std::string> & segments)
{
  if (segments != m_AlignmentSegments)
  {
    m_AlignmentSegments = segments;
    this->Modified();
  }
}

void
GeneralizedProcrustesFilter::GenerateData()
{
  const ShapeSampleSet * input = this->GetInput();
  if (input == nullptr)
  {
    cfThrowMacro("Procrustes: no input samples");
  }
  const Eigen::Index n = input->GetNumberOfSubjects();
  if (n < 2)
  {
    cfThrowMacro("Procrustes: " << n << " subject(s); at least 2 are needed");
  }
  const Eigen::Index             p = input->GetDimension() / 3;
  ShapeRepresenter::ValidityType alignMask = ShapeRepresenter::ValidityType::Constant(p, true);
  if (input->GetRepresenter() != nullptr && !m_AlignmentSegments.empty())
  {
    alignMask = input->GetRepresenter()->GetSegmentsMask(m_AlignmentSegments);
  }
  const auto   X = input->GetData();
  const auto   V = input->GetValidity();
  const auto & names = input->GetSubjectNames();

  // Alignment points of every subject (3×p views of the columns).
  auto pointsOf = [&](Eigen::Index j) { return Eigen::Map<const Points3>(X.col(j).data(), 3, p); };
  for (Eigen::Index j = 0; j < n; ++j)
  {
    if ((V.col(j) && alignMask).count() < 3)
    {
      cfThrowMacro(names[static_cast<size_t>(j)] << ": fewer than 3 valid points on the alignment segments");
    }
  }

  // Reference frame: the first subject.
  Points3                              mean = pointsOf(0);
  ShapeRepresenter::ValidityType       meanDefined = V.col(0) && alignMask;
  const Points3                        reference = mean;
  const ShapeRepresenter::ValidityType referenceDefined = meanDefined;

  std::vector<Eigen::Matrix4d> T(static_cast<size_t>(n), Eigen::Matrix4d::Identity());
  m_NumberOfIterations = 0;
  for (unsigned it = 0; it < m_MaximumNumberOfIterations; ++it)
  {
    ++m_NumberOfIterations;
    cf::ParallelFor(n, [&](Eigen::Index j) {
      const ShapeRepresenter::ValidityType use = V.col(j) && meanDefined;
      if (use.count() < 3)
      {
        return; // reported below
      }
      T[static_cast<size_t>(j)] = AlignPoints(pointsOf(j), mean, use, m_Scaling);
    });
    for (Eigen::Index j = 0; j < n; ++j)
    {
      if ((V.col(j) && meanDefined).count() < 3)
      {
        cfThrowMacro(names[static_cast<size_t>(j)]
                     << ": fewer than 3 valid alignment points shared with the other subjects");
      }
    }
    // New mean of the aligned subjects.
    Points3         sum = Points3::Zero(3, p);
    Eigen::VectorXi count = Eigen::VectorXi::Zero(p);
    double          logScale = 0.0;
    for (Eigen::Index j = 0; j < n; ++j)
    {
      const Eigen::Matrix4d & Tj = T[static_cast<size_t>(j)];
      const Points3           A = (Tj.topLeftCorner<3, 3>() * pointsOf(j)).colwise() + Tj.topRightCorner<3, 1>();
      for (Eigen::Index i = 0; i < p; ++i)
      {
        if (V(i, j) && alignMask[i])
        {
          sum.col(i) += A.col(i);
          ++count[i];
        }
      }
      logScale += std::log(std::cbrt(Tj.topLeftCorner<3, 3>().determinant()));
    }
    Points3                        newMean = Points3::Zero(3, p);
    ShapeRepresenter::ValidityType newDefined = ShapeRepresenter::ValidityType::Constant(p, false);
    for (Eigen::Index i = 0; i < p; ++i)
    {
      if (count[i] > 0)
      {
        newMean.col(i) = sum.col(i) / count[i];
        newDefined[i] = true;
      }
    }
    // Fix the frame: rigid to the reference, and the subjects' scales to a geometric mean of 1.
    {
      const Eigen::Matrix4d F = AlignPoints(newMean, reference, newDefined && referenceDefined, false);
      newMean = (F.topLeftCorner<3, 3>() * newMean).colwise() + F.topRightCorner<3, 1>();
      if (m_Scaling)
      {
        const double    g = std::exp(logScale / static_cast<double>(n));
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (Eigen::Index i = 0; i < p; ++i)
        {
          if (newDefined[i])
          {
            c += newMean.col(i);
          }
        }
        c /= static_cast<double>(newDefined.count());
        newMean = ((newMean.colwise() - c) / g).colwise() + c;
      }
    }
    double       change2 = 0.0;
    Eigen::Index changed = 0;
    for (Eigen::Index i = 0; i < p; ++i)
    {
      if (newDefined[i])
      {
        change2 += meanDefined[i] ? (newMean.col(i) - mean.col(i)).squaredNorm() : 0.0;
        ++changed;
      }
    }
    mean = newMean;
    meanDefined = newDefined;
    this->UpdateProgress(static_cast<float>(it + 1) / static_cast<float>(m_MaximumNumberOfIterations));
    if (std::sqrt(change2 / static_cast<double>(std::max<Eigen::Index>(changed, 1))) < m_Tolerance)
    {
      break;
    }
  }
  // Final transforms against the final mean, applied to every segment.
  Eigen::MatrixXd aligned(X.rows(), n);
  m_Transforms.assign(static_cast<size_t>(n), SimilarityTransform());
  double       residual2 = 0.0;
  Eigen::Index residualCount = 0;
  cf::ParallelFor(n, [&](Eigen::Index j) {
    const auto P = pointsOf(j);
    T[static_cast<size_t>(j)] = AlignPoints(P, mean, V.col(j) && meanDefined, m_Scaling);
    Decompose(T[static_cast<size_t>(j)], m_Transforms[static_cast<size_t>(j)]);
    const Eigen::Matrix4d & Tj = T[static_cast<size_t>(j)];
    Eigen::Map<Points3>     out(aligned.col(j).data(), 3, p);
    out = (Tj.topLeftCorner<3, 3>() * P).colwise() + Tj.topRightCorner<3, 1>();
  });
  for (Eigen::Index j = 0; j < n; ++j)
  {
    Eigen::Map<Points3> out(aligned.col(j).data(), 3, p);
    for (Eigen::Index i = 0; i < p; ++i)
    {
      if (V(i, j) && alignMask[i] && meanDefined[i])
      {
        residual2 += (out.col(i) - mean.col(i)).squaredNorm();
        ++residualCount;
      }
    }
  }
  m_ResidualRMS = std::sqrt(residual2 / static_cast<double>(std::max<Eigen::Index>(residualCount, 1)));

  ShapeSampleSet * output = this->GetOutput();
  output->SetRepresenter(input->GetRepresenter());
  output->SetData(std::move(aligned), V, names);
}

void
GeneralizedProcrustesFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "AlignmentSegments:";
  for (const auto & s : m_AlignmentSegments)
  {
    os << ' ' << s;
  }
  os << '\n';
  os << indent << "Scaling: " << (m_Scaling ? "similarity (7 dof)" : "rigid (6 dof)") << '\n';
  os << indent << "MaximumNumberOfIterations: " << m_MaximumNumberOfIterations << '\n';
  os << indent << "Tolerance: " << m_Tolerance << '\n';
  os << indent << "NumberOfIterations: " << m_NumberOfIterations << '\n';
  os << indent << "ResidualRMS: " << m_ResidualRMS << '\n';
}
} // namespace cf
