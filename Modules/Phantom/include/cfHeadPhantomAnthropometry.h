#ifndef cfHeadPhantomAnthropometry_h
#define cfHeadPhantomAnthropometry_h

#include "cfHeadPhantomGroundTruth.h"

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace cf
{
/** \class HeadPhantomAnthropometry
 * \brief The anthropometry of a phantom cohort: each subject's craniometric measures and tissue depths
 * (HeadPhantomGroundTruth::Measures, at template resolution) with its sex, age and BMI, summarised by group (sex, BMI
 * class) for comparison with published ranges (Modules/Phantom/README.md, "Cohort statistics").
 * \ingroup CranioFacePhantom
 */
class HeadPhantomAnthropometry
{
public:
  struct Subject
  {
    bool                          Male{ false };
    double                        Age{ 0.0 };
    double                        BodyMassIndex{ 0.0 };
    std::map<std::string, double> Measures;
  };
  struct Summary
  {
    double Mean{ 0.0 };
    double StandardDeviation{ 0.0 }; ///< sample standard deviation (0 below two subjects)
    int    Count{ 0 };
  };
  /** A group of subjects: its name (a table column) and who belongs to it. */
  struct Group
  {
    std::string                          Name;
    std::function<bool(const Subject &)> Contains;
  };

  /** A published adult range of a measure: the cohort's mean and standard deviation should fall within it. */
  struct PublishedRange
  {
    const char * Measure;
    double       MeanLow, MeanHigh, SdLow, SdHigh;
  };
  /** The ranges the phantom is held to, one per measure (sources: Modules/Phantom/README.md, "Cohort statistics"). */
  static const std::vector<PublishedRange> &
  PublishedRanges();
  /** The measures PublishedRanges() names, in its order. */
  static std::vector<std::string>
  PublishedMeasures();

  /** Subjects index 0 .. count - 1 of cohort `seed`, on the default anatomy (no CT is rendered). */
  static HeadPhantomAnthropometry
  Measure(std::uint64_t seed, int count);

  /** All, male, female, and the WHO BMI classes < 25, 25-30, >= 30 kg/m2. */
  static std::vector<Group>
  StandardGroups();

  Summary
  Summarise(const std::string & measure, const Group & group) const;

  /** One row per measure (mean +- sd per group), Markdown. */
  std::string
  MarkdownTable(const std::vector<std::string> & measures, const std::vector<Group> & groups) const;

  /** One line per published range of `measures` (all when empty) the cohort's mean or standard deviation misses
   * (empty: all within), and per length or breadth whose male/female ratio is outside 3-12 % (Howells: 5-8 %). */
  std::vector<std::string>
  OutOfPublishedRanges(const std::vector<std::string> & measures = {}) const;

  std::vector<Subject> Subjects;
};
} // namespace cf

#endif
