#ifndef cfCSVTable_h
#define cfCSVTable_h

#include <string>
#include <vector>

namespace cf
{
/** \class CSVTable
 * \brief A small table of results (named columns, rows of text or numbers) written as CSV.
 *
 * Numbers are written with 6 significant digits by default (enough for mm errors); text cells that hold a
 * comma or a quote are quoted. Write() goes through a temporary file renamed when complete.
 * \ingroup CranioFaceIO
 */
class CSVTable
{
public:
  CSVTable() = default;
  explicit CSVTable(std::vector<std::string> columns);

  const std::vector<std::string> &
  GetColumns() const
  {
    return m_Columns;
  }
  size_t
  GetNumberOfRows() const
  {
    return m_Rows.size();
  }
  const std::vector<std::string> &
  GetRow(size_t row) const
  {
    return m_Rows.at(row);
  }
  /** Throws when the cell count differs from the column count. */
  void
  AddRow(std::vector<std::string> cells);
  /** The cell of a row by column name; throws naming the column when absent. */
  const std::string &
  Get(size_t row, const std::string & column) const;
  double
  GetNumber(size_t row, const std::string & column) const;

  static std::string
  Format(double value, int significantDigits = 6);
  static std::string
  Format(long long value);

  std::string
  ToString() const;
  void
  Write(const std::string & fileName) const;
  /** Reads a table Write() (or a spreadsheet) writes: the first non-empty line names the columns, cells are
   * separated by commas, a quoted cell may hold commas, doubled quotes and line breaks, cells are trimmed, a UTF-8
   * byte-order mark and CRLF line ends are accepted, empty lines skipped. Throws one line naming the file (and the
   * line) when it cannot be read, is not text, has no header, an empty or repeated column name, a row with another
   * number of cells than the header, an unterminated quote, or is larger than `maximumBytes`. */
  static CSVTable
  Read(const std::string & fileName, size_t maximumBytes = 64u << 20);

private:
  std::vector<std::string>              m_Columns;
  std::vector<std::vector<std::string>> m_Rows;
};
} // namespace cf

#endif
