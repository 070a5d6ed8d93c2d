// Parameter declaration, YAML validation, --set overrides: the errors a researcher sees for bad input.
#include <gtest/gtest.h>

#include "talus/input.hpp"
#include "talus/params.hpp"

using talus::InputError;
using talus::ParamDecl;
using talus::Range;
using talus::SceneInput;

namespace {

ParamDecl rheology_decl() {
  ParamDecl d;
  d.real("friction_angle", 31.0, "deg", Range::open(0, 90), "friction angle")
      .integer("layers", 3, Range::closed(1, 10), "layers")
      .boolean("output_fields", true, "write fields")
      .choice("regularisation", "bercovier_engelman", {"bercovier_engelman", "papanastasiou"}, "regularisation")
      .reals("origin", {0.0, 0.0}, "m", Range::any(), "a point")
      .table("belos", "pass-through")
      .section("column", "the column", [](ParamDecl& s) {
        s.real("height", 0.2, "m", Range::positive(), "height").real("width", 0.1, "m", Range::positive(), "width");
      });
  return d;
}

std::string error_of(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    SceneInput in = SceneInput::parse(yaml, "scene.yaml", sets);
    in.validate("rheology", rheology_decl(), true);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Params, DefaultsFilledAndGivenTracked) {
  SceneInput in = SceneInput::parse("rheology: {type: mu_i, friction_angle: 33}\n", "scene.yaml");
  talus::Params p = in.validate("rheology", rheology_decl(), true);
  EXPECT_DOUBLE_EQ(p.real("friction_angle"), 33.0);
  EXPECT_TRUE(p.given("friction_angle"));
  EXPECT_EQ(p.integer("layers"), 3);
  EXPECT_FALSE(p.given("layers"));
  EXPECT_DOUBLE_EQ(p.real("column.height"), 0.2);
  EXPECT_EQ(p.string("regularisation"), "bercovier_engelman");
  EXPECT_EQ(in.type_of("rheology"), "mu_i");
}

TEST(Params, UnknownKeyNamesKeyFileLineAndSuggests) {
  const std::string e = error_of("rheology:\n  type: mu_i\n  friction_angel: 31\n");
  EXPECT_NE(e.find("scene.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("friction_angel"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'friction_angle'"), std::string::npos) << e;
}

TEST(Params, UnknownKeyInSection) {
  const std::string e = error_of("rheology: {type: x, column: {hieght: 1}}\n");
  EXPECT_NE(e.find("hieght"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'height'"), std::string::npos) << e;
}

TEST(Params, OutOfRangeSaysAllowedRange) {
  const std::string e = error_of("rheology: {type: x, friction_angle: 95}\n");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  EXPECT_NE(e.find("(0.0, 90.0)"), std::string::npos) << e;
  EXPECT_NE(e.find("95"), std::string::npos) << e;
  EXPECT_NE(e.find("deg"), std::string::npos) << e;
}

TEST(Params, WrongTypes) {
  EXPECT_NE(error_of("rheology: {type: x, friction_angle: steep}\n").find("expected a real number"), std::string::npos);
  EXPECT_NE(error_of("rheology: {type: x, layers: 2.5}\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of("rheology: {type: x, output_fields: maybe}\n").find("true or false"), std::string::npos);
  EXPECT_NE(error_of("rheology: {type: x, origin: 3}\n").find("list of real numbers"), std::string::npos);
  EXPECT_NE(error_of("rheology: {type: x, belos: 3}\n").find("block"), std::string::npos);
  const std::string c = error_of("rheology: {type: x, regularisation: papanastasiu}\n");
  EXPECT_NE(c.find("did you mean 'papanastasiou'"), std::string::npos) << c;
}

TEST(Params, SetOverridesAndNamesCommandLine) {
  SceneInput in = SceneInput::parse("rheology: {type: mu_i}\n", "scene.yaml",
                                    {"rheology.friction_angle=40", "rheology.column.height=0.4"});
  talus::Params p = in.validate("rheology", rheology_decl(), true);
  EXPECT_DOUBLE_EQ(p.real("friction_angle"), 40.0);
  EXPECT_DOUBLE_EQ(p.real("column.height"), 0.4);
  const std::string e = error_of("rheology: {type: mu_i}\n", {"rheology.friction_angle=120"});
  EXPECT_NE(e.find("--set rheology.friction_angle"), std::string::npos) << e;
  EXPECT_NE(error_of("rheology: {type: mu_i}\n", {"nonsense"}).find("expected key=value"), std::string::npos);
}

// A key of the file's scene block may be set without the `scene.` prefix (the issue's `--set column.height=0.4`); a
// first component that is a top-level block, or that the scene block does not have, keeps its meaning.
TEST(Params, SceneKeysMayOmitTheScenePrefix) {
  SceneInput in = SceneInput::parse("scene: {type: x, column: {width: 0.083, height: 0.1663}}\n"
                                    "rheology: {type: mu_i}\n",
                                    "scene.yaml", {"column.height=0.4", "rheology.friction_angle=40"});
  EXPECT_NO_THROW(in.check_top_level({"scene", "rheology"}));
  const talus::Params scene = in.validate("scene", rheology_decl(), true);
  EXPECT_DOUBLE_EQ(scene.real("column.height"), 0.4);
  EXPECT_DOUBLE_EQ(scene.real("column.width"), 0.083);
  EXPECT_DOUBLE_EQ(in.validate("rheology", rheology_decl(), true).real("friction_angle"), 40.0);
  // an out-of-range value names the full key it was set as
  SceneInput bad = SceneInput::parse("scene: {type: x, column: {width: 0.083, height: 0.1663}}\n", "scene.yaml",
                                     {"column.height=-1"});
  try {
    bad.validate("scene", rheology_decl(), true);
    ADD_FAILURE() << "a negative height was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set scene.column.height"), std::string::npos) << e.what();
  }
  // not a key of the scene block: a top-level block, unknown here
  SceneInput other = SceneInput::parse("scene: {type: x}\n", "scene.yaml", {"column.height=0.4"});
  EXPECT_THROW(other.check_top_level({"scene"}), InputError);
}

TEST(Params, TablePassesThrough) {
  SceneInput in = SceneInput::parse(
      "rheology: {type: x, belos: {\"Convergence Tolerance\": 1.0e-8, \"Maximum Iterations\": 200, Verbose: false}}\n",
      "scene.yaml");
  talus::Params p = in.validate("rheology", rheology_decl(), true);
  const talus::Table& t = p.table("belos");
  ASSERT_EQ(t.entries.size(), 3u);
  EXPECT_EQ(t.entries[0].first, "Convergence Tolerance");
  EXPECT_DOUBLE_EQ(std::get<double>(t.entries[0].second), 1e-8);
  EXPECT_EQ(std::get<long long>(t.entries[1].second), 200);
  EXPECT_EQ(std::get<bool>(t.entries[2].second), false);
}

TEST(Params, TopLevelBlocksChecked) {
  SceneInput in = SceneInput::parse("rheolgy: {type: mu_i}\n", "scene.yaml");
  try {
    in.check_top_level({"scene", "rheology"});
    FAIL() << "unknown block accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'rheology'"), std::string::npos) << e.what();
  }
}

TEST(Params, SyntaxErrorHasLine) {
  try {
    SceneInput::parse("a: [1, 2\nb: 3\n", "scene.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.yaml:"), std::string::npos) << e.what();
  }
}

TEST(Params, RequiredMissingAndFail) {
  ParamDecl d;
  d.real_required("grain_diameter", "m", Range::positive(), "mean grain diameter");
  SceneInput in = SceneInput::parse("rheology: {type: x}\n", "scene.yaml");
  EXPECT_THROW(in.validate("rheology", d, true), InputError);
  SceneInput ok = SceneInput::parse("rheology: {type: x, grain_diameter: 1e-3}\n", "scene.yaml");
  talus::Params p = ok.validate("rheology", d, true);
  try {
    p.fail("grain_diameter", "too small for this test");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.yaml:1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rheology.grain_diameter"), std::string::npos) << e.what();
  }
}

TEST(Params, DeclarationYamlIsAnnotated) {
  const std::string y = talus::declaration_yaml("rheology", "mu_i", "mu(I)", rheology_decl());
  EXPECT_NE(y.find("type: mu_i"), std::string::npos);
  EXPECT_NE(y.find("friction_angle: 31.0  # friction angle  [deg]  range (0.0, 90.0)"), std::string::npos) << y;
  EXPECT_NE(y.find("  column:\n    height: 0.2"), std::string::npos) << y;
}
