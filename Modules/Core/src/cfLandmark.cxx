#include "cfLandmark.h"

#include <algorithm>

#include "cfMacro.h"

#include <map>
#include <set>

namespace cf
{
LandmarkPairs
PairLandmarksByLabel(const LandmarkList & first, const LandmarkList & second, const std::string & firstName,
                     const std::string & secondName)
{
  std::map<std::string, const Landmark *> bySecond;
  std::set<std::string>                   secondTwice;
  for (const auto & l : second)
  {
    if (!bySecond.emplace(l.Label, &l).second)
    {
      secondTwice.insert(l.Label);
    }
  }
  LandmarkPairs         pairs;
  std::set<std::string> firstLabels;
  for (const auto & l : first)
  {
    const bool again = !firstLabels.insert(l.Label).second;
    const auto it = bySecond.find(l.Label);
    if (it == bySecond.end())
    {
      if (!again)
      {
        pairs.Unpaired.push_back(l.Label);
      }
      continue;
    }
    if (again)
    {
      cfThrowMacro(firstName << ": label '" << l.Label << "' appears twice");
    }
    if (secondTwice.count(l.Label))
    {
      cfThrowMacro(secondName << ": label '" << l.Label << "' appears twice");
    }
    pairs.First.push_back(l);
    pairs.Second.push_back(*it->second);
  }
  for (const auto & [label, landmark] : bySecond)
  {
    if (!firstLabels.count(label))
    {
      pairs.Unpaired.push_back(label);
    }
  }
  return pairs;
}

bool
SameLabelsAndPositions(const LandmarkList & a, const LandmarkList & b)
{
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const Landmark & x, const Landmark & y) {
    return x.Label == y.Label && x.Position == y.Position;
  });
}
} // namespace cf
