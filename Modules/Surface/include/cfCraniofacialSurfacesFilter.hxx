#ifndef cfCraniofacialSurfacesFilter_hxx
#define cfCraniofacialSurfacesFilter_hxx

#include "cfCraniofacialSurfacesFilter.h"

#include "cfMacro.h"
#include "cfSoftTissueDepth.h"

#include "itkProgressAccumulator.h"

#include <cmath>

namespace cf
{
template <typename TInputImage>
CraniofacialSurfacesFilter<TInputImage>::CraniofacialSurfacesFilter()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(4);
  for (unsigned int i = 1; i < 4; ++i)
  {
    this->SetNthOutput(i, this->MakeOutput(i));
  }
  m_MandiblePlaneOrigin.Fill(0.0);
  m_MandiblePlaneNormal.Fill(0.0);
  m_MandiblePlaneNormal[2] = -1.0;
  m_SkinPlaneOrigin.Fill(0.0);
  m_SkinPlaneNormal.Fill(0.0);
  m_SkinPlaneNormal[2] = 1.0;

  m_Thresholds = ThresholdsCalculatorType::New();
  m_MandibleFilter = MandibleFilterType::New();
  m_BoneSurface = LabelSurfaceFilterType::New();
  m_SkinMask = SkinMaskFilterType::New();
  m_SkinSurface = SkinSurfaceFilterType::New();
  m_SkinSurface->SetInputName("skin");
  m_SkinClip = PlaneClipMeshFilter::New();
  const char * names[3] = { "cranium surface", "mandible surface", "skin surface" };
  for (unsigned int i = 0; i < 3; ++i)
  {
    m_Connectivity[i] = MeshConnectivityFilter::New();
    m_Connectivity[i]->SetInputName(names[i]);
    m_Smoothing[i] = WindowedSincSmoothMeshFilter::New();
    m_Smoothing[i]->SetInputName(names[i]);
    m_Smoothing[i]->SetInput(m_Connectivity[i]->GetOutput());
    m_Decimation[i] = DecimateMeshFilter::New();
    m_Decimation[i]->SetInputName(names[i]);
    m_Decimation[i]->SetInput(m_Smoothing[i]->GetOutput());
  }
  m_SkinClip->SetInputName(names[Skin]);
  m_Smoothing[OtherBone] = WindowedSincSmoothMeshFilter::New();
  m_Smoothing[OtherBone]->SetInputName("other bone surface");
  m_Decimation[OtherBone] = DecimateMeshFilter::New();
  m_Decimation[OtherBone]->SetInputName("other bone surface");
  m_Decimation[OtherBone]->SetInput(m_Smoothing[OtherBone]->GetOutput());

  // The fixed wiring; GenerateData only passes the input and the parameters.
  m_BoneSurface->SetLabelImage(m_MandibleFilter->GetOutput());
  m_BoneSurface->SetLabels(
    { MandibleFilterType::CraniumLabel, MandibleFilterType::MandibleLabel, MandibleFilterType::OtherBoneLabel });
  m_Connectivity[Cranium]->SetInput(m_BoneSurface->GetOutput(0));
  m_Connectivity[Mandible]->SetInput(m_BoneSurface->GetOutput(1));
  m_Smoothing[OtherBone]->SetInput(m_BoneSurface->GetOutput(2));
  m_SkinSurface->SetInput(m_SkinMask->GetOutput());
  m_Connectivity[Skin]->SetInput(m_SkinSurface->GetOutput());
  m_SkinClip->SetInput(m_Connectivity[Skin]->GetOutput());

  // The bone labels and the skin's masked grey values are the largest intermediates: free them once contoured.
  m_MandibleFilter->ReleaseDataFlagOn();
  m_SkinMask->ReleaseDataFlagOn();
}

template <typename TInputImage>
void
CraniofacialSurfacesFilter<TInputImage>::SetMandibleSeeds(const PointListType & seeds)
{
  if (seeds != m_MandibleSeeds)
  {
    m_MandibleSeeds = seeds;
    this->Modified();
  }
}

template <typename TInputImage>
void
CraniofacialSurfacesFilter<TInputImage>::GenerateInputRequestedRegion()
{
  if (auto * input = const_cast<TInputImage *>(this->GetInput()))
  {
    input->SetRequestedRegionToLargestPossibleRegion();
  }
}

template <typename TInputImage>
void
CraniofacialSurfacesFilter<TInputImage>::GenerateData()
{
  const TInputImage * input = this->GetInput();
  if (input == nullptr)
  {
    cfThrowMacro(m_InputName << ": no image");
  }
  if (input->GetBufferPointer() == nullptr)
  {
    cfThrowMacro(m_InputName << ": the image holds no voxels (an earlier update with ReleaseInputData consumed them)");
  }
  const auto size = input->GetBufferedRegion().GetSize();
  if (size[0] < 2 || size[1] < 2 || size[2] < 2)
  {
    cfThrowMacro(m_InputName << ": " << size[0] << "x" << size[1] << "x" << size[2]
                             << " voxels; a volume of at least 2 voxels along each axis is needed");
  }
  auto progress = itk::ProgressAccumulator::New();
  progress->SetMiniPipelineFilter(this);
  progress->RegisterInternalFilter(m_Thresholds, 0.05f);
  progress->RegisterInternalFilter(m_MandibleFilter, 0.25f);
  progress->RegisterInternalFilter(m_BoneSurface, 0.15f);
  progress->RegisterInternalFilter(m_SkinMask, 0.2f);
  progress->RegisterInternalFilter(m_SkinSurface, 0.1f);
  for (unsigned int i = 0; i < 3; ++i)
  {
    progress->RegisterInternalFilter(m_Connectivity[i], 0.02f);
    progress->RegisterInternalFilter(m_Smoothing[i], 0.04f);
    progress->RegisterInternalFilter(m_Decimation[i], 0.02f);
  }

  for (itk::ProcessObject * po : std::initializer_list<itk::ProcessObject *>{ m_BoneSurface,
                                                                              m_SkinSurface,
                                                                              m_SkinClip,
                                                                              m_Connectivity[0],
                                                                              m_Connectivity[1],
                                                                              m_Connectivity[2],
                                                                              m_Smoothing[0],
                                                                              m_Smoothing[1],
                                                                              m_Smoothing[2],
                                                                              m_Smoothing[3],
                                                                              m_Decimation[0],
                                                                              m_Decimation[1],
                                                                              m_Decimation[2],
                                                                              m_Decimation[3] })
  {
    po->SetReleaseDataFlag(m_ReleaseIntermediateData);
  }

  // Thresholds: the image statistics are computed only when a mode needs them.
  if (m_ThresholdMode == ThresholdModeType::Fixed)
  {
    m_ChosenBoneThreshold = m_BoneThreshold;
    m_ChosenSkinThreshold = m_SkinThreshold;
    m_UsedOtsu = false;
  }
  else
  {
    m_Thresholds->SetInput(input);
    m_Thresholds->Update();
    m_UsedOtsu = m_Thresholds->ChooseThresholds(
      m_ThresholdMode, m_BoneThreshold, m_SkinThreshold, m_ChosenBoneThreshold, m_ChosenSkinThreshold);
  }
  if (!std::isfinite(m_ChosenBoneThreshold) || !std::isfinite(m_ChosenSkinThreshold))
  {
    cfThrowMacro(m_InputName << ": the bone and skin thresholds must be finite numbers");
  }
  auto dataRange = [this, input]() {
    const auto * v = input->GetBufferPointer();
    const auto   n = input->GetBufferedRegion().GetNumberOfPixels();
    double       lo = static_cast<double>(v[0]), hi = lo;
    for (size_t i = 1; i < n; ++i)
    {
      lo = std::min(lo, static_cast<double>(v[i]));
      hi = std::max(hi, static_cast<double>(v[i]));
    }
    std::ostringstream os;
    os << "voxel values " << lo << " to " << hi;
    return os.str();
  };

  // Metal, before the skin stage may take over the input's buffer. Its threshold maps like the other two: the line
  // through (skin, bone) in the user's values and the chosen ones (identity in Fixed mode, the peak calibration for
  // uncalibrated data).
  m_MetalRegions.clear();
  if (std::isfinite(m_MetalThreshold) && m_ThresholdMode != ThresholdModeType::Otsu &&
      m_BoneThreshold != m_SkinThreshold)
  {
    const double metal = m_ChosenSkinThreshold + (m_ChosenBoneThreshold - m_ChosenSkinThreshold) /
                                                   (m_BoneThreshold - m_SkinThreshold) *
                                                   (m_MetalThreshold - m_SkinThreshold);
    m_MetalRegions = FindMetalArtifactRegions(input, metal, m_MetalArtifactRadius, m_MetalArtifactSliceMargin);
  }
  auto withoutMetal = [this, input](const TriangleMesh * mesh) {
    return RemoveMetalArtifactRegions(*mesh, input, m_MetalRegions);
  };

  // Bone branch.
  m_MandibleFilter->SetInput(input);
  m_MandibleFilter->SetBoneThreshold(m_ChosenBoneThreshold);
  m_MandibleFilter->SetMethod(m_MandibleMethod);
  m_MandibleFilter->SetMaximumErosionRadius(m_MaximumErosionRadius);
  m_MandibleFilter->SetMandibleSeeds(m_MandibleSeeds);
  m_MandibleFilter->SetPlaneOrigin(m_MandiblePlaneOrigin);
  m_MandibleFilter->SetPlaneNormal(m_MandiblePlaneNormal);
  m_BoneSurface->SetInput(input);
  m_BoneSurface->SetIsoValue(m_ChosenBoneThreshold);
  m_BoneSurface->Update();
  if (m_BoneSurface->GetOutput(0)->GetNumberOfTriangles() == 0)
  {
    cfThrowMacro(m_InputName << ": no bone surface at threshold " << m_ChosenBoneThreshold << " (" << dataRange()
                             << ")");
  }
  for (unsigned int i : { Cranium, Mandible })
  {
    if (m_BoneSurface->GetOutput(i)->GetNumberOfTriangles() == 0)
    {
      this->GetOutput(i)->Initialize(); // no mandible found: an empty mesh, see GetSeparationMethod()
      continue;
    }
    m_Smoothing[i]->SetNumberOfIterations(m_SmoothingIterations);
    m_Smoothing[i]->SetPassBand(m_SmoothingPassBand);
    m_Decimation[i]->SetTargetNumberOfPoints(i == Cranium ? m_CraniumTargetNumberOfPoints
                                                          : m_MandibleTargetNumberOfPoints);
    m_Decimation[i]->Update();
    this->GetOutput(i)->Graft(m_MetalRegions.empty() ? TriangleMesh::Pointer(m_Decimation[i]->GetOutput())
                                                     : withoutMetal(m_Decimation[i]->GetOutput()));
    if (m_ReleaseIntermediateData)
    {
      m_Decimation[i]->GetOutput()->ReleaseData();
    }
  }

  if (m_BoneSurface->GetOutput(2)->GetNumberOfTriangles() == 0)
  {
    this->GetOutput(OtherBone)->Initialize();
  }
  else
  {
    m_Smoothing[OtherBone]->SetNumberOfIterations(m_SmoothingIterations);
    m_Smoothing[OtherBone]->SetPassBand(m_SmoothingPassBand);
    m_Decimation[OtherBone]->SetTargetNumberOfPoints(m_MandibleTargetNumberOfPoints);
    m_Decimation[OtherBone]->Update();
    this->GetOutput(OtherBone)->Graft(m_MetalRegions.empty()
                                        ? TriangleMesh::Pointer(m_Decimation[OtherBone]->GetOutput())
                                        : withoutMetal(m_Decimation[OtherBone]->GetOutput()));
    if (m_ReleaseIntermediateData)
    {
      m_Decimation[OtherBone]->GetOutput()->ReleaseData();
    }
  }

  // Skin branch.
  m_SkinMask->SetInput(input);
  m_SkinMask->SetSkinThreshold(m_ChosenSkinThreshold);
  m_SkinMask->SetOpeningRadius(m_SkinOpeningRadius);
  m_SkinMask->SetBoneThreshold(m_ChosenBoneThreshold);
  // Last reader of the CT: it may take over the input's buffer (the input is released after it).
  m_SkinMask->SetInPlace(m_ReleaseInputData);
  m_SkinSurface->SetIsoValue(m_ChosenSkinThreshold);
  m_SkinSurface->Update();
  if (m_SkinSurface->GetOutput()->GetNumberOfTriangles() == 0)
  {
    // The input may have been released: the range comes from the skin stage's record of it.
    cfThrowMacro(m_InputName << ": no skin surface at threshold " << m_ChosenSkinThreshold << " (voxel values "
                             << m_SkinMask->GetInputMinimum() << " to " << m_SkinMask->GetInputMaximum() << ")");
  }
  if (m_ClipSkin)
  {
    m_SkinClip->SetPlaneOrigin(m_SkinPlaneOrigin);
    m_SkinClip->SetPlaneNormal(m_SkinPlaneNormal);
    m_Smoothing[Skin]->SetInput(m_SkinClip->GetOutput());
  }
  else
  {
    m_Smoothing[Skin]->SetInput(m_Connectivity[Skin]->GetOutput());
  }
  m_Smoothing[Skin]->SetNumberOfIterations(m_SmoothingIterations);
  m_Smoothing[Skin]->SetPassBand(m_SmoothingPassBand);
  m_Decimation[Skin]->SetTargetNumberOfPoints(m_SkinTargetNumberOfPoints);
  if (m_ClipSkin)
  {
    m_SkinClip->Update();
    if (m_SkinClip->GetOutput()->GetNumberOfTriangles() == 0)
    {
      cfThrowMacro(m_InputName << ": no skin lies above the clipping plane (origin " << m_SkinPlaneOrigin << ", normal "
                               << m_SkinPlaneNormal << ")");
    }
  }
  m_Decimation[Skin]->Update();
  this->GetOutput(Skin)->Graft(m_MetalRegions.empty() ? TriangleMesh::Pointer(m_Decimation[Skin]->GetOutput())
                                                      : withoutMetal(m_Decimation[Skin]->GetOutput()));
  if (m_ReleaseIntermediateData)
  {
    m_Decimation[Skin]->GetOutput()->ReleaseData();
  }
  m_SoftTissueDepth = 0.0;
  if (m_MinimumSoftTissueDepth > 0.0)
  {
    m_SoftTissueDepth = MedianSoftTissueDepth(
      *this->GetOutput(Skin), { this->GetOutput(Cranium), this->GetOutput(Mandible), this->GetOutput(OtherBone) });
    if (m_SoftTissueDepth < m_MinimumSoftTissueDepth)
    {
      cfThrowMacro(m_InputName << ": not a head CT: the bone lies right under the skin (median depth "
                               << m_SoftTissueDepth << " mm, a head has at least " << m_MinimumSoftTissueDepth
                               << " mm of soft tissue over it): an MR image, or thresholds (bone "
                               << m_ChosenBoneThreshold << ", skin " << m_ChosenSkinThreshold
                               << ") that take soft tissue for bone?");
    }
  }
  this->UpdateProgress(1.0f);
}

template <typename TInputImage>
void
CraniofacialSurfacesFilter<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InputName: " << m_InputName << '\n';
  os << indent << "ThresholdMode: " << ThresholdsCalculatorType::ModeName(m_ThresholdMode) << '\n';
  os << indent << "BoneThreshold: " << m_BoneThreshold << '\n';
  os << indent << "SkinThreshold: " << m_SkinThreshold << '\n';
  os << indent
     << "MandibleMethod: " << (m_MandibleMethod == MandibleMethodType::Automatic ? "Automatic" : "CuttingPlane")
     << '\n';
  os << indent << "MaximumErosionRadius: " << m_MaximumErosionRadius << '\n';
  os << indent << "MandibleSeeds: " << m_MandibleSeeds.size() << '\n';
  os << indent << "MandiblePlaneOrigin: " << m_MandiblePlaneOrigin << '\n';
  os << indent << "MandiblePlaneNormal: " << m_MandiblePlaneNormal << '\n';
  os << indent << "MetalThreshold: " << m_MetalThreshold << '\n';
  os << indent << "MetalArtifactRadius: " << m_MetalArtifactRadius << '\n';
  os << indent << "MetalArtifactSliceMargin: " << m_MetalArtifactSliceMargin << '\n';
  os << indent << "MetalArtifactRegions: " << m_MetalRegions.size() << '\n';
  os << indent << "MinimumSoftTissueDepth: " << m_MinimumSoftTissueDepth << '\n';
  os << indent << "SoftTissueDepth: " << m_SoftTissueDepth << '\n';
  os << indent << "SkinOpeningRadius: " << m_SkinOpeningRadius << '\n';
  os << indent << "SkinMaximumDistanceFromBone: " << this->GetSkinMaximumDistanceFromBone() << '\n';
  os << indent << "ClipSkin: " << m_ClipSkin << '\n';
  os << indent << "SkinPlaneOrigin: " << m_SkinPlaneOrigin << '\n';
  os << indent << "SkinPlaneNormal: " << m_SkinPlaneNormal << '\n';
  os << indent << "ReleaseIntermediateData: " << m_ReleaseIntermediateData << '\n';
  os << indent << "ReleaseInputData: " << m_ReleaseInputData << '\n';
  os << indent << "SmoothingIterations: " << m_SmoothingIterations << '\n';
  os << indent << "SmoothingPassBand: " << m_SmoothingPassBand << '\n';
  os << indent << "CraniumTargetNumberOfPoints: " << m_CraniumTargetNumberOfPoints << '\n';
  os << indent << "MandibleTargetNumberOfPoints: " << m_MandibleTargetNumberOfPoints << '\n';
  os << indent << "SkinTargetNumberOfPoints: " << m_SkinTargetNumberOfPoints << '\n';
  os << indent << "ChosenBoneThreshold: " << m_ChosenBoneThreshold << '\n';
  os << indent << "ChosenSkinThreshold: " << m_ChosenSkinThreshold << '\n';
  os << indent << "UsedOtsu: " << m_UsedOtsu << '\n';
  os << indent << "SeparationMethod: " << MandibleFilterType::SeparationTypeName(this->GetSeparationMethod()) << '\n';
}
} // namespace cf

#endif
