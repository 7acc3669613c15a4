// `props collide` as a user runs it: verdicts in input order for each method, the output's exact
// keys, and bad half-spaces refused with exit 1, a message naming the place, and nothing written.

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include "cli_harness.h"

namespace {

using namespace props_cli;

std::string slurp(const fs::path& p) {
  return readAll(p);
}

// An axis-aligned box [lo, hi] as six planes [nx, ny, nz, d].
std::string box(double x0, double y0, double z0, double x1, double y1, double z1) {
  std::ostringstream s;
  s.precision(17);
  s << "[[1,0,0," << x1 << "],[-1,0,0," << -x0 << "],[0,1,0," << y1 << "],[0,-1,0," << -y0
    << "],[0,0,1," << z1 << "],[0,0,-1," << -z0 << "]]";
  return s.str();
}

fs::path writePairs(const std::string& name, const std::string& pairs) {
  const fs::path dir = fs::temp_directory_path() / "props_cli_collide";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << "{\"pairs\": [" << pairs << "]}\n";
  return p;
}

const std::string kUnit = box(-0.5, -0.5, -0.5, 0.5, 0.5, 0.5);

// Pairs: faces touching, 1 um apart, one inside the other, two bars of aspect 10 crossing near
// an end, an L-shaped union with a box in its corner (clear) and on its leg (touching).
std::string casePairs() {
  const std::string L =
      "[" + box(0, -0.1, 0, 1, 0.1, 0.2) + "," + box(0, -0.1, 0, 0.2, 0.1, 1) + "]";
  return "{\"a\": [" + kUnit + "], \"b\": [" + box(0.5, -0.2, -0.2, 1.5, 0.2, 0.2) + "]}," +
         "{\"a\": [" + kUnit + "], \"b\": [" + box(0.500001, -0.2, -0.2, 1.5, 0.2, 0.2) + "]}," +
         "{\"a\": [" + kUnit + "], \"b\": [" + box(-0.1, -0.1, -0.1, 0.1, 0.0, 0.1) + "]}," +
         "{\"a\": [" + box(-1, -0.1, -0.1, 1, 0.1, 0.1) + "], \"b\": [" +
         box(0.8, 0.05, -0.1, 1.0, 2.05, 0.1) + "]}," + "{\"a\": " + L + ", \"b\": [" +
         box(0.45, -0.05, 0.45, 0.75, 0.05, 0.75) + "]}," + "{\"a\": " + L + ", \"b\": [" +
         box(0.2, -0.05, 0.85, 0.3, 0.05, 0.95) + "]}";
}

TEST(CliCollide, VerdictsInInputOrderForEachMethod) {
  const fs::path in = writePairs("cases.json", casePairs());
  const fs::path out = in.parent_path() / "out.json";
  for (const std::string method : {"exact", "hybrid"}) {
    fs::remove(out);
    const Result r =
        props("collide --pairs " + in.string() + " --method " + method + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string json = slurp(out);
    EXPECT_NE(json.find("\"method\": \"" + method + "\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"collide\": [\n    true,\n    false,\n    true,\n    true,\n    false,\n"
                        "    true\n  ]"),
              std::string::npos)
        << json;
    EXPECT_NE(json.find("\"ns_per_pair\": "), std::string::npos) << json;
  }
  // The default is hybrid; pierce with eps_d = 1 cm reports the 1 um gap (eq. 4-5) and misses the
  // crossing bars.
  ASSERT_EQ(props("collide --pairs " + in.string() + " --out " + out.string()).status, 0);
  EXPECT_NE(slurp(out).find("\"method\": \"hybrid\""), std::string::npos);
  ASSERT_EQ(props("collide --pairs " + in.string() + " --method pierce --eps-d 0.01 --out " +
                  out.string())
                .status,
            0);
  const std::string pierce = slurp(out);
  EXPECT_NE(pierce.find("\"collide\": [\n    true,\n    true,\n    true,\n    false,"),
            std::string::npos)
      << pierce;
}

TEST(CliCollide, DegenerateHalfSpacesAreRefusedAndNothingIsWritten) {
  const fs::path out = fs::temp_directory_path() / "props_cli_collide" / "never.json";
  struct Case {
    std::string b, message;
  };
  const std::vector<Case> cases = {
      {"[[[1,0,0,1],[-1,0,0,1],[0,0,0,1],[0,-1,0,1],[0,0,1,1],[0,0,-1,1]]]",
       "pairs[0].b[0][2]: zero normal"},
      {"[[[1,0,0,1],[-1,0,0,1],[0,1,0,1],[0,-1,0,1],[0,0,1,1]]]",
       "pairs[0].b[0]: the half-spaces are unbounded (open towards (0.000000, 0.000000, "
       "-1.000000))"},
      {"[[[1,0,0,-2],[-1,0,0,1],[0,1,0,1],[0,-1,0,1],[0,0,1,1],[0,0,-1,1]]]",
       "pairs[0].b[0]: the half-spaces are empty (no point satisfies all of them)"},
      {"[[[2,0,0,1],[-1,0,0,1],[0,1,0,1],[0,-1,0,1],[0,0,1,1],[0,0,-1,1]]]",
       "pairs[0].b[0][0]: expected a unit normal, got one of length 2.000000"},
      {"[]", "pairs[0].b: expected a non-empty list of convex polyhedra"},
      {"[[[1,0,0]]]", "pairs[0].b[0][0]: expected a plane [nx, ny, nz, d], got [1,0,0]"}};
  for (const Case& c : cases) {
    fs::remove(out);
    const fs::path in = writePairs("bad.json", "{\"a\": [" + kUnit + "], \"b\": " + c.b + "}");
    const Result r = props("collide --pairs " + in.string() + " --out " + out.string());
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find(in.string() + ": " + c.message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
  const fs::path in = writePairs("ok.json", "{\"a\": [" + kUnit + "], \"b\": [" + kUnit + "]}");
  const Result method =
      props("collide --pairs " + in.string() + " --method gjk --out " + out.string());
  EXPECT_EQ(method.status, 1);
  EXPECT_NE(method.out.find("--method 'gjk': expected pierce, exact or hybrid"), std::string::npos);
  EXPECT_EQ(props("collide --out " + out.string()).status, 2);  // --pairs is required
  const fs::path broken = writePairs("broken.json", "{");
  std::ofstream(broken) << "{\"pairs\": [";
  const Result parse = props("collide --pairs " + broken.string() + " --out " + out.string());
  EXPECT_EQ(parse.status, 1);
  EXPECT_NE(parse.out.find(broken.string() + ": not valid JSON"), std::string::npos) << parse.out;
  EXPECT_FALSE(fs::exists(out));
  // Found by the pair-file fuzzer: a number too large for a double ended the program (an
  // exception JSON's parser throws besides its syntax errors).
  std::ofstream(broken) << "{\"pairs\": [1e77777777]}";
  const Result huge = props("collide --pairs " + broken.string() + " --out " + out.string());
  EXPECT_EQ(huge.status, 1) << huge.out;
  EXPECT_NE(huge.out.find(broken.string() + ": not valid JSON"), std::string::npos) << huge.out;
  // A polyhedron of more planes than the limit is refused before it is built.
  std::string planes;
  for (int i = 0; i < 5000; ++i) planes += std::string(i ? "," : "") + "[1,0,0,1]";
  std::ofstream(broken) << "{\"pairs\": [{\"a\": [[" + planes + "]], \"b\": [" + kUnit + "]}]}";
  const Result many = props("collide --pairs " + broken.string() + " --out " + out.string());
  EXPECT_EQ(many.status, 1) << many.out;
  EXPECT_NE(many.out.find("5000 planes; the limit is 4096 planes per polyhedron"),
            std::string::npos)
      << many.out;
}

}  // namespace
