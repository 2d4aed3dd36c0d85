#ifndef cfLandmarkSet_h
#define cfLandmarkSet_h

#include "cfLandmark.h"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace cf
{

/** \class LandmarkSet
 * \brief An ordered list of landmarks (a Slicer point list), found by label.
 *
 * Labels need not be unique in a Slicer file; Find() returns the first match. Positions are LPS.
 * \ingroup CranioFaceIO */
class LandmarkSet
{
public:
  using ContainerType = std::vector<Landmark>;

  LandmarkSet() = default;
  explicit LandmarkSet(ContainerType landmarks)
    : m_Landmarks(std::move(landmarks))
  {}

  /** Name of the point list (Slicer's node name); "" when unknown. */
  std::string Name;

  void
  Add(const std::string & label, const std::array<double, 3> & position, const std::string & description = "")
  {
    m_Landmarks.push_back(Landmark{ label, position, description });
  }
  void
  Add(const Landmark & landmark)
  {
    m_Landmarks.push_back(landmark);
  }

  std::size_t
  Size() const
  {
    return m_Landmarks.size();
  }
  bool
  Empty() const
  {
    return m_Landmarks.empty();
  }
  const Landmark &
  operator[](std::size_t i) const
  {
    return m_Landmarks[i];
  }
  Landmark &
  operator[](std::size_t i)
  {
    return m_Landmarks[i];
  }

  /** First landmark with this label, or nullptr. */
  const Landmark *
  Find(const std::string & label) const;
  /** Position of the landmark with this label; throws itk::ExceptionObject naming the label when absent. */
  const std::array<double, 3> &
  GetPosition(const std::string & label) const;
  std::vector<std::string>
  GetLabels() const;

  ContainerType::const_iterator
  begin() const
  {
    return m_Landmarks.begin();
  }
  ContainerType::const_iterator
  end() const
  {
    return m_Landmarks.end();
  }
  const ContainerType &
  GetLandmarks() const
  {
    return m_Landmarks;
  }

private:
  ContainerType m_Landmarks;
};
} // namespace cf

#endif
