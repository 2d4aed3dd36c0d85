#ifndef cfCapturedStderr_h
#define cfCapturedStderr_h

#include "cfStringUtilities.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>

namespace cf
{
/** \brief What libraries write on fd 2 during a read, taken from it, so that a reader reports one line.
 *
 * ITK's image and transform IOs print outside ITK's output window: MetaIO with std::cerr, NIfTI's library and
 * HDF5 with fprintf(stderr), VNL (the NIfTI IO's SVD) with std::cerr, GDCM with its own stream. The readers make
 * the text part of their error when the read fails and a one-line warning when it succeeds. fd 2 is
 * process-wide: this is not safe against another thread printing (or reading) at the same time; our programs
 * read files one at a time, never concurrently within one process. fd 2 is restored on every path (Take, or the
 * destructor during an exception); nested captures restore in order. \ingroup CranioFaceCore */
class CapturedStderr
{
public:
  CapturedStderr()
  {
    std::fflush(stderr);
    std::cerr.flush();
    m_Capture = ::memfd_create("cf-stderr", 0);
    m_Saved = m_Capture >= 0 ? ::dup(2) : -1;
    if (m_Saved < 0 || ::dup2(m_Capture, 2) < 0)
    {
      Close(); // no capture: the read prints as it would without us
    }
  }
  ~CapturedStderr() { Take(); }
  CapturedStderr(const CapturedStderr &) = delete;
  CapturedStderr &
  operator=(const CapturedStderr &) = delete;

  /** Restores fd 2 and returns what was written on it, made one line and safe to print (empty if nothing). */
  std::string
  Take()
  {
    if (m_Saved < 0)
    {
      return "";
    }
    std::fflush(stderr);
    std::cerr.flush();
    ::dup2(m_Saved, 2);
    const off_t size = ::lseek(m_Capture, 0, SEEK_END);
    std::string text(size > 0 ? static_cast<std::size_t>(std::min<off_t>(size, 4096)) : 0, '\0');
    if (!text.empty() && ::pread(m_Capture, text.data(), text.size(), 0) < 0)
    {
      text.clear();
    }
    Close();
    return QuoteInputBytes(OneLine(text), 200);
  }

private:
  void
  Close()
  {
    if (m_Saved >= 0)
    {
      ::close(m_Saved);
    }
    if (m_Capture >= 0)
    {
      ::close(m_Capture);
    }
    m_Saved = -1;
    m_Capture = -1;
  }

  int m_Capture{ -1 };
  int m_Saved{ -1 };
};
} // namespace cf

#endif
