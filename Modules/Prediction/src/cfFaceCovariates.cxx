#include "cfFaceCovariates.h"

#include "cfCSVTable.h"
#include "cfMacro.h"
#include "cfStringUtilities.h"

#include <cstdlib>

namespace cf
{
namespace
{
const char * const Names[NumberOfFaceCovariates] = { "sex", "age", "bmi" };

/** The whole cell as a number, or NaN when it is not one. */
double
ParseNumber(const std::string & text)
{
  if (text.empty())
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  char *       end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() ? v : std::numeric_limits<double>::quiet_NaN();
}

bool
IsUnknown(const std::string & lower)
{
  return lower.empty() || lower == "na" || lower == "n/a" || lower == "nan" || lower == "unknown" || lower == "?";
}
} // namespace

const char *
FaceCovariateName(FaceCovariate covariate)
{
  return Names[static_cast<unsigned>(covariate)];
}

FaceCovariate
FaceCovariateFromName(const std::string & name)
{
  const std::string lower = ToLower(Trim(name));
  for (unsigned c = 0; c < NumberOfFaceCovariates; ++c)
  {
    if (lower == Names[c])
    {
      return static_cast<FaceCovariate>(c);
    }
  }
  cfThrowMacro("unknown covariate \"" << QuoteInputBytes(name) << "\" (known: sex, age, bmi)");
}

void
ValidateFaceCovariate(FaceCovariate covariate, double value, const std::string & context)
{
  static const double low[NumberOfFaceCovariates] = { -1.0, 0.0, 10.0 };
  static const double high[NumberOfFaceCovariates] = { 1.0, 130.0, 100.0 };
  static const char * unit[NumberOfFaceCovariates] = { "", " years", " kg/m²" };
  const unsigned      c = static_cast<unsigned>(covariate);
  if (!std::isfinite(value) || value < low[c] || value > high[c])
  {
    cfThrowMacro(context << ": " << Names[c] << ' ' << value << " is not a plausible value (" << low[c] << " to "
                         << high[c] << unit[c] << (c == 0 ? ": +1 male, -1 female" : "") << ")");
  }
}

void
FaceCovariateValues::Set(FaceCovariate c, double value, const std::string & context)
{
  ValidateFaceCovariate(c, value, context);
  Values[static_cast<unsigned>(c)] = value;
}

std::vector<std::string>
FaceCovariateValues::KnownNames() const
{
  std::vector<std::string> names;
  for (unsigned c = 0; c < NumberOfFaceCovariates; ++c)
  {
    if (std::isfinite(Values[c]))
    {
      names.emplace_back(Names[c]);
    }
  }
  return names;
}

FaceCovariateValues
FaceCovariateValues::Restricted(const std::vector<std::string> & names) const
{
  FaceCovariateValues r;
  for (const auto & name : names)
  {
    const auto c = static_cast<unsigned>(FaceCovariateFromName(name));
    r.Values[c] = Values[c];
  }
  return r;
}

double
ParseSex(const std::string & text, const std::string & context)
{
  const std::string lower = ToLower(Trim(text));
  if (IsUnknown(lower))
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (lower == "m" || lower == "male" || lower == "man")
  {
    return 1.0;
  }
  if (lower == "f" || lower == "female" || lower == "woman")
  {
    return -1.0;
  }
  const double v = ParseNumber(lower);
  if (std::isfinite(v) && v >= -1.0 && v <= 1.0)
  {
    return v;
  }
  cfThrowMacro(context << ": sex \"" << QuoteInputBytes(text)
                       << "\" is not one of male / m / +1, female / f / -1, a number in [-1, 1], or empty / NA");
}

std::vector<std::vector<std::string>>
AllFaceCovariateSubsets()
{
  std::vector<std::vector<std::string>> subsets;
  for (unsigned mask = 0; mask < (1u << NumberOfFaceCovariates); ++mask)
  {
    std::vector<std::string> s;
    for (unsigned c = 0; c < NumberOfFaceCovariates; ++c)
    {
      if (mask & (1u << c))
      {
        s.emplace_back(Names[c]);
      }
    }
    subsets.push_back(std::move(s));
  }
  return subsets;
}

std::map<std::string, FaceCovariateValues>
ReadFaceCovariateTable(const std::string & fileName)
{
  const CSVTable table = CSVTable::Read(fileName);
  int            subjectColumn = -1;
  int            column[NumberOfFaceCovariates] = { -1, -1, -1 };
  for (size_t c = 0; c < table.GetColumns().size(); ++c)
  {
    const std::string name = ToLower(table.GetColumns()[c]);
    if (name == "subject")
    {
      subjectColumn = static_cast<int>(c);
    }
    for (unsigned k = 0; k < NumberOfFaceCovariates; ++k)
    {
      if (name == Names[k])
      {
        column[k] = static_cast<int>(c);
      }
    }
  }
  if (subjectColumn < 0)
  {
    cfThrowMacro(fileName << ": no column \"subject\" (expected columns subject, sex, age, bmi)");
  }
  if (column[0] < 0 && column[1] < 0 && column[2] < 0)
  {
    cfThrowMacro(fileName << ": none of the columns sex, age, bmi");
  }
  std::map<std::string, FaceCovariateValues> values;
  for (size_t r = 0; r < table.GetNumberOfRows(); ++r)
  {
    const auto &        row = table.GetRow(r);
    const std::string   context = fileName + ": row " + std::to_string(r + 1);
    const std::string & subject = row[static_cast<size_t>(subjectColumn)];
    if (subject.empty())
    {
      cfThrowMacro(context << ": no subject name");
    }
    FaceCovariateValues v;
    for (unsigned k = 0; k < NumberOfFaceCovariates; ++k)
    {
      if (column[k] < 0)
      {
        continue;
      }
      const std::string & cell = row[static_cast<size_t>(column[k])];
      const auto          covariate = static_cast<FaceCovariate>(k);
      if (covariate == FaceCovariate::Sex)
      {
        const double sex = ParseSex(cell, context);
        if (std::isfinite(sex))
        {
          v.Set(covariate, sex, context);
        }
        continue;
      }
      if (IsUnknown(ToLower(cell)))
      {
        continue;
      }
      const double number = ParseNumber(cell);
      if (!std::isfinite(number))
      {
        cfThrowMacro(context << ": " << Names[k] << " \"" << QuoteInputBytes(cell) << "\" is not a number");
      }
      v.Set(covariate, number, context);
    }
    if (!values.emplace(subject, v).second)
    {
      cfThrowMacro(context << ": subject \"" << QuoteInputBytes(subject) << "\" has a second row");
    }
  }
  return values;
}

void
WriteFaceCovariateTable(const std::string & fileName, const std::vector<std::string> & subjects,
                        const std::vector<FaceCovariateValues> & values)
{
  if (subjects.size() != values.size())
  {
    cfThrowMacro(fileName << ": " << subjects.size() << " subjects and " << values.size() << " covariate rows");
  }
  CSVTable table({ "subject", "sex", "age", "bmi" });
  for (size_t i = 0; i < subjects.size(); ++i)
  {
    const auto & v = values[i];
    const double sex = v.Get(FaceCovariate::Sex);
    auto         cell = [](double x) { return std::isfinite(x) ? CSVTable::Format(x, 10) : std::string(); };
    table.AddRow({ subjects[i],
                   sex == 1.0    ? std::string("male")
                   : sex == -1.0 ? std::string("female")
                                 : cell(sex),
                   cell(v.Get(FaceCovariate::Age)),
                   cell(v.Get(FaceCovariate::BodyMassIndex)) });
  }
  table.Write(fileName);
}
} // namespace cf
