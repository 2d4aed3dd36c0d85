#include "cfHeadPhantomAnthropometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cf
{
namespace
{
// Sex dimorphism of cranial length and bizygomatic breadth (male mean / female mean - 1), Howells 1973: 5-8 %.
constexpr double kMinimumDimorphism = 0.03;
constexpr double kMaximumDimorphism = 0.12;
} // namespace

HeadPhantomAnthropometry
HeadPhantomAnthropometry::Measure(std::uint64_t seed, int count)
{
  HeadPhantomAnthropometry a;
  for (int i = 0; i < count; ++i)
  {
    const HeadPhantomSubject s(seed, static_cast<std::uint64_t>(i));
    Subject                  subject;
    subject.Male = s.IsMale();
    subject.Age = s.GetAge();
    subject.BodyMassIndex = s.GetBodyMassIndex();
    subject.Measures = HeadPhantomGroundTruth::Compute(s, false).Measures;
    a.Subjects.push_back(std::move(subject));
  }
  return a;
}

const std::vector<HeadPhantomAnthropometry::PublishedRange> &
HeadPhantomAnthropometry::PublishedRanges()
{
  // Craniometry: Howells 1973/1989 (GOL, XCB, ZYB), Farkas 1994 (n-gn); depths: the pooled means of Stephan & Simpson
  // 2008 and De Greef et al. 2006 widened by the spread between populations (README: which values are whose).
  static const std::vector<PublishedRange> ranges = {
    { "maximumCranialLength", 176, 192, 4, 10 }, { "maximumCranialBreadth", 134, 150, 3.5, 9 },
    { "bizygomaticBreadth", 122, 138, 3.5, 9 },  { "morphologicalFaceHeight", 110, 128, 4, 10 },
    { "depthGlabella", 4.5, 6.5, 0.2, 1.5 },     { "depthNasion", 5.5, 8.0, 0.2, 1.5 },
    { "depthRhinion", 2.0, 4.0, 0.1, 1.2 },      { "depthMidPhiltrum", 10.0, 13.0, 0.4, 2.5 },
    { "depthUpperLip", 10.0, 14.5, 0.4, 3.0 },   { "depthPogonion", 9.5, 12.5, 0.5, 2.5 },
    { "depthMenton", 5.5, 9.0, 0.5, 3.0 },       { "depthInfraorbital", 4.5, 9.0, 0.3, 2.5 },
    { "depthZygion", 5.0, 10.0, 0.3, 2.5 },
  };
  return ranges;
}

std::vector<std::string>
HeadPhantomAnthropometry::PublishedMeasures()
{
  std::vector<std::string> names;
  for (const auto & r : PublishedRanges())
  {
    names.emplace_back(r.Measure);
  }
  return names;
}

std::vector<HeadPhantomAnthropometry::Group>
HeadPhantomAnthropometry::StandardGroups()
{
  return { { "all", [](const Subject &) { return true; } },
           { "male", [](const Subject & s) { return s.Male; } },
           { "female", [](const Subject & s) { return !s.Male; } },
           { "BMI < 25", [](const Subject & s) { return s.BodyMassIndex < 25.0; } },
           { "BMI 25-30", [](const Subject & s) { return s.BodyMassIndex >= 25.0 && s.BodyMassIndex < 30.0; } },
           { "BMI >= 30", [](const Subject & s) { return s.BodyMassIndex >= 30.0; } } };
}

HeadPhantomAnthropometry::Summary
HeadPhantomAnthropometry::Summarise(const std::string & measure, const Group & group) const
{
  Summary r;
  double  sum = 0.0, squares = 0.0;
  for (const auto & s : Subjects)
  {
    const auto it = s.Measures.find(measure);
    if (it != s.Measures.end() && group.Contains(s))
    {
      sum += it->second;
      squares += it->second * it->second;
      ++r.Count;
    }
  }
  if (r.Count > 0)
  {
    r.Mean = sum / r.Count;
  }
  if (r.Count > 1)
  {
    r.StandardDeviation = std::sqrt(std::max(0.0, (squares - r.Count * r.Mean * r.Mean) / (r.Count - 1)));
  }
  return r;
}

std::vector<std::string>
HeadPhantomAnthropometry::OutOfPublishedRanges(const std::vector<std::string> & measures) const
{
  std::vector<std::string> out;
  const auto               groups = StandardGroups();
  char                     line[256];
  for (const auto & r : PublishedRanges())
  {
    if (!measures.empty() && std::find(measures.begin(), measures.end(), r.Measure) == measures.end())
    {
      continue;
    }
    const Summary s = this->Summarise(r.Measure, groups[0]);
    if (s.Count < static_cast<int>(Subjects.size()) || s.Mean < r.MeanLow || s.Mean > r.MeanHigh ||
        s.StandardDeviation < r.SdLow || s.StandardDeviation > r.SdHigh)
    {
      std::snprintf(line,
                    sizeof(line),
                    "%s: mean %.2f sd %.2f over %d subjects (published mean %.1f-%.1f, sd %.1f-%.1f)",
                    r.Measure,
                    s.Mean,
                    s.StandardDeviation,
                    s.Count,
                    r.MeanLow,
                    r.MeanHigh,
                    r.SdLow,
                    r.SdHigh);
      out.emplace_back(line);
    }
  }
  for (const char * m : { "maximumCranialLength", "bizygomaticBreadth" })
  {
    const double male = this->Summarise(m, groups[1]).Mean, female = this->Summarise(m, groups[2]).Mean;
    const double dimorphism = female > 0.0 ? male / female - 1.0 : 0.0;
    if (dimorphism < kMinimumDimorphism || dimorphism > kMaximumDimorphism)
    {
      std::snprintf(line, sizeof(line), "%s: male/female %.1f %% (published 3-12 %%)", m, 100.0 * dimorphism);
      out.emplace_back(line);
    }
  }
  return out;
}

std::string
HeadPhantomAnthropometry::MarkdownTable(const std::vector<std::string> & measures,
                                        const std::vector<Group> &       groups) const
{
  std::ostringstream out;
  out << "| measure (mm) |";
  for (const auto & g : groups)
  {
    int n = 0;
    for (const auto & s : Subjects)
    {
      n += g.Contains(s) ? 1 : 0;
    }
    out << ' ' << g.Name << " (n = " << n << ") |";
  }
  out << "\n|---|";
  for (size_t k = 0; k < groups.size(); ++k)
  {
    out << "---|";
  }
  out << '\n';
  for (const auto & m : measures)
  {
    out << "| " << m << " |";
    for (const auto & g : groups)
    {
      const Summary s = this->Summarise(m, g);
      char          cell[64];
      std::snprintf(cell, sizeof(cell), " %.1f ± %.1f |", s.Mean, s.StandardDeviation);
      out << (s.Count > 0 ? cell : " – |");
    }
    out << '\n';
  }
  return out.str();
}
} // namespace cf
