#ifndef cfFaceCovariates_h
#define cfFaceCovariates_h

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace cf
{
/** What an investigator may know of a subject besides the skull: the anthropologist's sex and age estimates and a
 * body-mass estimate. Soft-tissue depth depends on all three, so a face prediction conditions on those known.
 * \ingroup CranioFacePrediction */
enum class FaceCovariate : unsigned
{
  Sex,          ///< +1 male, −1 female (values in between: an uncertain estimate)
  Age,          ///< years
  BodyMassIndex ///< kg/m²
};
constexpr unsigned NumberOfFaceCovariates = 3;

/** "sex", "age", "bmi": the names in CSV headers, model files, CLIs (--sex, --age, --bmi) and result tables. */
const char *
FaceCovariateName(FaceCovariate covariate);
/** The covariate named `name`; throws naming the valid names otherwise. */
FaceCovariate
FaceCovariateFromName(const std::string & name);

/** One subject's covariates; each is known or not (NaN). \ingroup CranioFacePrediction */
struct FaceCovariateValues
{
  std::array<double, NumberOfFaceCovariates> Values{ std::numeric_limits<double>::quiet_NaN(),
                                                     std::numeric_limits<double>::quiet_NaN(),
                                                     std::numeric_limits<double>::quiet_NaN() };

  bool
  IsKnown(FaceCovariate c) const
  {
    return std::isfinite(Values[static_cast<unsigned>(c)]);
  }
  double
  Get(FaceCovariate c) const
  {
    return Values[static_cast<unsigned>(c)];
  }
  /** Sets a value after checking it is plausible for a living person (ValidateFaceCovariate). */
  void
  Set(FaceCovariate c, double value, const std::string & context);
  void
  Forget(FaceCovariate c)
  {
    Values[static_cast<unsigned>(c)] = std::numeric_limits<double>::quiet_NaN();
  }
  bool
  Empty() const
  {
    return KnownNames().empty();
  }
  /** The names of the known covariates, in FaceCovariate order. */
  std::vector<std::string>
  KnownNames() const;
  /** Only the covariates named in `names` kept. */
  FaceCovariateValues
  Restricted(const std::vector<std::string> & names) const;
};

/** Throws one line "<context>: <name> <value> ..." when `value` is not finite or outside what a person can have:
 * sex outside [−1, 1], age outside [0, 130] years, BMI outside [10, 100] kg/m². Values inside these bounds but outside
 * a model's training range are the model's concern (ShapeCovariateModel::CheckRange). */
void
ValidateFaceCovariate(FaceCovariate covariate, double value, const std::string & context);

/** The sex written in a table or on a command line: "m", "male", "man", "+1", "1" → +1; "f", "female", "woman",
 * "-1" → −1 (any case); a number in [−1, 1] as itself; "", "na", "n/a", "unknown", "?" → NaN (unknown). Anything
 * else throws one line naming `context` and the accepted values. */
double
ParseSex(const std::string & text, const std::string & context);

/** Every subset of the covariates, as sorted name lists in FaceCovariate order: {}, {sex}, {age}, {sex, age}, …,
 * {sex, age, bmi} (2³ = 8). */
std::vector<std::vector<std::string>>
AllFaceCovariateSubsets();

/** Reads a covariate table: a CSV with a column "subject" and any of "sex", "age", "bmi" (column names in any case;
 * other columns are ignored), one row per subject, empty cells or NA for unknown values. Throws one line naming the
 * file and line: no subject column, none of the covariate columns, a repeated or empty subject, a sex that is not a
 * sex, an age or BMI that is not a number or not plausible (ValidateFaceCovariate). \ingroup CranioFacePrediction */
std::map<std::string, FaceCovariateValues>
ReadFaceCovariateTable(const std::string & fileName);
/** Writes a covariate table ReadFaceCovariateTable reads (subject, sex as male / female or the number, age, bmi;
 * empty cells for unknown values), through a temporary file renamed when complete. */
void
WriteFaceCovariateTable(const std::string & fileName, const std::vector<std::string> & subjects,
                        const std::vector<FaceCovariateValues> & values);
} // namespace cf

#endif
