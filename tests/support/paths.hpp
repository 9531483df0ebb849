#pragma once
// Where the tests find the source tree's data. The absolute paths live in one small object
// (tests/support/paths.cpp), not in every test source, so that a compiler cache reuses the test objects
// between clones at different paths.
#include <string>

namespace flexlink::test {

std::string source_dir();     //!< the project's source tree (data/ is under it)
std::string test_data_dir();  //!< its tests/ folder

}  // namespace flexlink::test
