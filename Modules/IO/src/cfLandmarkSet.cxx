#include "cfLandmarkSet.h"

#include "cfMacro.h"

namespace cf
{
const Landmark *
LandmarkSet::Find(const std::string & label) const
{
  for (const auto & landmark : m_Landmarks)
  {
    if (landmark.Label == label)
    {
      return &landmark;
    }
  }
  return nullptr;
}

const std::array<double, 3> &
LandmarkSet::GetPosition(const std::string & label) const
{
  const Landmark * landmark = this->Find(label);
  if (landmark == nullptr)
  {
    cfThrowMacro("landmark '" << label << "' not found" << (Name.empty() ? std::string() : " in " + Name));
  }
  return landmark->Position;
}

std::vector<std::string>
LandmarkSet::GetLabels() const
{
  std::vector<std::string> labels;
  labels.reserve(m_Landmarks.size());
  for (const auto & landmark : m_Landmarks)
  {
    labels.push_back(landmark.Label);
  }
  return labels;
}
} // namespace cf
