#include "cfHeadPhantomLatentModel.h"

#include "cfMacro.h"
#include "cfPhantomMath.h"

namespace cf
{
const std::vector<HeadPhantomLatentModel::Factor> &
HeadPhantomLatentModel::GetFactors()
{
  static const std::vector<Factor> factors = [] {
    std::vector<Factor> f = {
      { "size", "overall scale of the head, 2.5 %", true },
      { "sex", "sign gives the sex (+ male); males 3 % larger, stronger brow ridges, mastoids and jaw", true },
      { "cranialBreadth", "left-right scale of the head, 3 %", true },
      { "cranialLength", "anterior-posterior scale of the head, 2.5 %", true },
      { "vaultHeight", "vertical scale of the head, 3 %", true },
      { "facialHeight", "vertical stretch of the face below the nasion, 4 %", true },
      { "facialWidth", "left-right stretch of the mid-face (bizygomatic breadth), 3.5 %", true },
      { "prognathism", "forward shift of both jaws, 2.5 mm", true },
      { "orbitSize", "scale of the orbits and eyes about their centres, 6 %", true },
      { "apertureSize", "scale of the piriform aperture and nose base, 8 %", true },
      { "jawWidth", "left-right stretch of the mandible (bigonial breadth), 5 %", true },
      { "chinProjection", "forward shift of the chin, 2 mm", true },
      { "mouthOpening", "mandible rotation about the condylar axis: 2 deg + 1.5 deg per unit, in [0, 6] deg", true },
    };
    const char axis[3] = { 'x', 'y', 'z' };
    for (unsigned int k = 0; k < NumberOfResidualCenters; ++k)
    {
      for (int a = 0; a < 3; ++a)
      {
        f.push_back(
          { "residual" + std::to_string(k) + axis[a],
            "smooth residual displacement (Gaussian RBF, sigma 35 mm) at centre " + std::to_string(k) + ", 1.2 mm",
            true });
      }
    }
    const std::vector<Factor> face = {
      { "bodyMass", "soft-tissue thickness, 12 % at chin, 10 % at cheeks and jaw, less on forehead and nose", false },
      { "noseProjection", "nose tip forward, 2.5 mm", false },
      { "noseWidth", "alar width, 8 %", false },
      { "noseDroop", "nose tip downward, 2 mm", false },
      { "lipFullness", "lip thickness, 1.5 mm", false },
      { "cheekFullness", "buccal and malar thickness, 1 mm", false },
      { "chinSoftTissue", "chin soft-tissue thickness, 1.2 mm", false },
    };
    f.insert(f.end(), face.begin(), face.end());
    return f;
  }();
  return factors;
}

unsigned int
HeadPhantomLatentModel::GetFactorIndex(const std::string & name)
{
  const auto & f = GetFactors();
  for (unsigned int i = 0; i < f.size(); ++i)
  {
    if (f[i].Name == name)
    {
      return i;
    }
  }
  cfThrowMacro("latent factor '" << name << "': unknown name");
}

HeadPhantomLatentModel::VectorType
HeadPhantomLatentModel::Sample(std::uint64_t seed, std::uint64_t index)
{
  VectorType z(NumberOfFactors);
  for (unsigned int k = 0; k < NumberOfFactors; ++k)
  {
    z[k] = phantom::Clamp(phantom::Normal(seed, index, k), -ClampValue, ClampValue);
  }
  return z;
}

HeadPhantomLatentModel::VectorType
HeadPhantomLatentModel::SampleFaceFactors(std::uint64_t seed, std::uint64_t index, std::uint64_t draw)
{
  VectorType z(NumberOfFaceFactors);
  const auto key = phantom::Hash(seed, index, 0x0FACEULL + draw);
  for (unsigned int k = 0; k < NumberOfFaceFactors; ++k)
  {
    z[k] = phantom::Clamp(phantom::Normal(key, draw, k), -ClampValue, ClampValue);
  }
  return z;
}

HeadPhantomLatentModel::VectorType
HeadPhantomLatentModel::Validate(const VectorType & z)
{
  if (z.size() != static_cast<Eigen::Index>(NumberOfFactors))
  {
    cfThrowMacro("latent vector: " << z.size() << " values given, " << NumberOfFactors << " expected");
  }
  if (!z.allFinite())
  {
    cfThrowMacro("latent vector: non-finite value (NaN or infinity)");
  }
  return z.cwiseMax(-ClampValue).cwiseMin(ClampValue);
}
} // namespace cf
