#ifndef cfParallelFor_h
#define cfParallelFor_h

#include "itkMultiThreaderBase.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace cf
{
/** Runs f(begin, end) over [0, n) in chunks of `chunkSize` indices on ITK's thread pool, with at most `threads`
 * threads (0 = ITK's global default). Every index belongs to exactly one call, so results written per index do not
 * depend on the thread count. An exception thrown by f is rethrown by ITK's pool to the caller.
 * \ingroup CranioFaceCore */
template <typename IndexType, typename F>
void
ParallelForChunks(IndexType n, std::size_t chunk, unsigned int threads, F && f)
{
  if (n <= 0)
  {
    return;
  }
  const auto chunkSize = static_cast<IndexType>(std::max<std::size_t>(chunk, 1));
  auto       threader = itk::MultiThreaderBase::New();
  if (threads > 0)
  {
    threader->SetMaximumNumberOfThreads(threads);
    threader->SetNumberOfWorkUnits(threads);
  }
  threader->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>((n + chunkSize - 1) / chunkSize),
    [&](itk::SizeValueType c) {
      const IndexType begin = static_cast<IndexType>(c) * chunkSize;
      f(begin, std::min(n, begin + chunkSize));
    },
    nullptr);
}

/** Runs f(i) for every i in [0, n) on ITK's thread pool, `chunkSize` consecutive indices per task (larger chunks
 * for cheap bodies); see ParallelForChunks. \ingroup CranioFaceCore */
template <typename IndexType, typename F>
void
ParallelFor(IndexType n, F && f, std::size_t chunkSize = 1, unsigned int threads = 0)
{
  ParallelForChunks(n, chunkSize, threads, [&](IndexType begin, IndexType end) {
    for (IndexType i = begin; i < end; ++i)
    {
      f(i);
    }
  });
}

/** Runs job(k) for k in [0, n) on `workers` threads of its own, handing out one job at a time (for few long jobs,
 * such as whole subjects, that run ITK filters themselves and so must not occupy ITK's pool). The first exception
 * stops the handing out and is rethrown once every worker has finished. \ingroup CranioFaceCore */
template <typename F>
void
RunJobsOnWorkerThreads(std::size_t n, unsigned int workers, F && job)
{
  std::atomic<std::size_t> next{ 0 };
  std::exception_ptr       error;
  std::mutex               lock;
  auto                     work = [&] {
    for (std::size_t k = next++; k < n; k = next++)
    {
      try
      {
        job(k);
      }
      catch (...)
      {
        const std::lock_guard<std::mutex> guard(lock);
        if (!error)
        {
          error = std::current_exception();
        }
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned int t = 1; t < std::max(1u, workers); ++t)
  {
    pool.emplace_back(work);
  }
  work();
  for (auto & t : pool)
  {
    t.join();
  }
  if (error)
  {
    std::rethrow_exception(error);
  }
}
} // namespace cf

#endif
