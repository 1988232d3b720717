/**
 * @file TestHelpers.h
 * @brief Small helpers shared by the Core unit tests: printing a measured figure, and checking
 * the std::invalid_argument messages that name a problem and its fix.
 */
#ifndef FoldRemoval_Testing_TestHelpers_h
#define FoldRemoval_Testing_TestHelpers_h

#include <gtest/gtest.h>

#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>

namespace foldremoval
{
namespace testhelpers
{

/// Prints "[ measured ] what = value", a figure the test measured (not asserted on).
inline void Report(const std::string& what, double value)
{
  std::cout << "[ measured ] " << what << " = " << value << std::endl;
}

/// The message of the std::invalid_argument that call throws, or "" when it throws none.
inline std::string ThrownMessage(const std::function<void()>& call)
{
  try
  {
    call();
  }
  catch (const std::invalid_argument& error)
  {
    return error.what();
  }
  return "";
}

inline bool Contains(const std::string& text, const std::string& part)
{
  return text.find(part) != std::string::npos;
}

/// Expects call to throw std::invalid_argument with a message containing fragment.
inline void ExpectInvalidArgument(const std::function<void()>& call, const std::string& fragment)
{
  try
  {
    call();
    ADD_FAILURE() << "no error where one mentioning \"" << fragment << "\" was expected";
  }
  catch (const std::invalid_argument& error)
  {
    EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos)
      << "message \"" << error.what() << "\" does not mention \"" << fragment << "\"";
  }
}

} // namespace testhelpers
} // namespace foldremoval

#endif
