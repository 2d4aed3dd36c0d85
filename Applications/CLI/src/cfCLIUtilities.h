#ifndef cfCLIUtilities_h
#define cfCLIUtilities_h

#include "cfCLIParameterDescription.h"

#include <string>
#include <vector>

// Helpers private to CranioFaceCLI (not installed).
namespace cf
{
namespace cli
{
/** Shortest text that reads back to the same double ("300", "0.1", "1e-05"); whole numbers always as plain
 * digits ("100000", never "1e+05"), so integer parameters read as integers. */
std::string
FormatNumber(double value);

/** Splits on `separator`, trimming blanks around each piece; "" gives no pieces. */
std::vector<std::string>
Split(const std::string & s, char separator);

std::string
Join(const std::vector<std::string> & pieces, const std::string & separator);

std::string
Trim(const std::string & s);

/** Whole-string conversions; false when `text` is not exactly one number (no trailing junk, finite). */
bool
ParseInteger(const std::string & text, long long & value);
bool
ParseDouble(const std::string & text, double & value);

/** The pieces a value of a numeric kind is made of: the comma-separated numbers of a vector, point or region, the
 * text itself for a number or a numeric enumeration; none for other kinds. */
std::vector<std::string>
NumericPieces(ParameterKind kind, const std::string & text);
/** Each piece as a number of the kind (ParseInteger for the integer kinds, else ParseDouble) into `numbers`; false at
 * the first piece that is not one. */
bool
ParseNumbers(ParameterKind kind, const std::vector<std::string> & pieces, std::vector<double> & numbers);
/** Integer, integer-vector and integer-enumeration. */
bool
IsIntegerKind(ParameterKind kind);

/** Escapes &, <, >, " and ' for XML text and attribute values. */
std::string
XMLEscape(const std::string & s);

/** Collapses every run of whitespace (newlines included) into one space, so a message fits on one line. */
std::string
OneLine(const std::string & s);
} // namespace cli
} // namespace cf

#endif
