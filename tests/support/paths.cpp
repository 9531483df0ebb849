#include "support/paths.hpp"

std::string flexlink::test::source_dir() { return FLEXLINK_SOURCE_DIR; }
std::string flexlink::test::test_data_dir() { return FLEXLINK_TEST_DATA_DIR; }
