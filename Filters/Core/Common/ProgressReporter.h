/**
 * @file ProgressReporter.h
 * @brief Forwards progress to a caller's callback and turns its "stop" into an exception.
 *
 * The algorithms report the fraction done through a std::function<bool(double)>; when it
 * returns false, Report throws AbortRequested, which the algorithm's entry point catches
 * to return a result marked Aborted. VTK-free.
 */
#ifndef FoldRemoval_ProgressReporter_h
#define FoldRemoval_ProgressReporter_h

#include <algorithm>
#include <functional>

namespace foldremoval
{

/// Thrown by ProgressReporter::Report when the callback asks to stop.
struct AbortRequested
{
};

class ProgressReporter
{
public:
  /// Keeps a reference: the callback must outlive the reporter. An empty callback never stops.
  explicit ProgressReporter(const std::function<bool(double)>& callback)
    : Callback(callback)
  {
  }
  /// Calls the callback with fraction clamped to [0, 1]; throws AbortRequested on false.
  void Report(double fraction) const
  {
    if (this->Callback && !this->Callback(std::min(1.0, std::max(0.0, fraction))))
    {
      throw AbortRequested();
    }
  }

private:
  const std::function<bool(double)>& Callback;
};

} // namespace foldremoval

#endif
