#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "softbench/bench/results_io.h"

using namespace sb::bench;
namespace fs = std::filesystem;

namespace {
std::string Slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
fs::path TempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("softbench_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}
}  // namespace

TEST_CASE("atomic write replaces the file and leaves no temp file", "[bench][results]") {
  const fs::path d = TempDir("atomic");
  const std::string p = (d / "sub" / "a.txt").string();
  WriteFileAtomic(p, "first");
  CHECK(Slurp(p) == "first");
  WriteFileAtomic(p, "second, longer content");
  CHECK(Slurp(p) == "second, longer content");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d / "sub")) files += e.is_regular_file();
  CHECK(files == 1);
  CHECK_THROWS_AS(WriteFileAtomic("/proc/definitely/not/here.txt", "x"), std::runtime_error);
  fs::remove_all(d);
}

TEST_CASE("no NaN or inf reaches JSON: non-finite numbers become null", "[bench][results]") {
  nlohmann::json j = {{"a", NAN}, {"b", {{"c", INFINITY}, {"d", 1.5}}}, {"e", {1.0, -INFINITY}}};
  const std::string text = DumpJson(j);
  CHECK(text.find("NaN") == std::string::npos);
  CHECK(text.find("nan") == std::string::npos);
  CHECK(text.find("inf") == std::string::npos);
  const auto back = nlohmann::json::parse(text);
  CHECK(back["a"].is_null());
  CHECK(back["b"]["c"].is_null());
  CHECK(back["b"]["d"] == 1.5);
  CHECK(back["e"][1].is_null());
  CHECK(Num(NAN).is_null());
  CHECK(Num(2.0) == 2.0);
}

TEST_CASE("CSV: non-finite cells are empty, text is quoted, rows are checked", "[bench][results]") {
  CsvTable t({"time_s", "rmse_m", "status"});
  t.NewRow();
  t.Add(0.1);
  t.Add(NAN);
  t.Add(std::string("ok"));
  t.NewRow();
  t.Add(0.2);
  t.Add(0.001);
  t.Add(std::string("a,\"b\""));
  const std::string s = t.Text();
  CHECK(s == "time_s,rmse_m,status\n0.1,,ok\n0.2,0.001,\"a,\"\"b\"\"\"\n");
  CHECK(s.find("nan") == std::string::npos);
  t.NewRow();
  t.Add(1.0);
  CHECK_THROWS_AS(t.Text(), std::logic_error);
}
