#pragma once
// A scratch directory removed with everything in it when the test is done.
#include <filesystem>
#include <random>
#include <string>

namespace flexlink::test {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "flexlink_test_") {
    std::random_device entropy;
    path_ = std::filesystem::temp_directory_path() / (prefix + std::to_string(entropy()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  //! The path of `name` inside it.
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace flexlink::test
