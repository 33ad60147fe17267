// AnchoringOptions::inference is a typed pgm::SolverSpec: ICM with its
// default options as in the paper, any MAP method with its options, and
// options the method rejects refused by AnchoringOptions::validate.

#include <string>

#include <gtest/gtest.h>

#include "anchoring/anchoring_system.hpp"
#include "pgm/methods.hpp"

namespace anchoring {
namespace {

TEST(AnchoringInferenceOptions, DefaultIsIcmWithItsDefaultOptions) {
  const AnchoringOptions o;
  EXPECT_EQ(o.inference.method(), pgm::Method::kIcm);
  EXPECT_EQ(pgm::to_string(o.inference), pgm::to_string(pgm::SolverSpec(pgm::Method::kIcm)));
  EXPECT_EQ(o.inference.options_as<pgm::IcmOptions>().max_sweeps, pgm::IcmOptions{}.max_sweeps);
  EXPECT_NO_THROW(o.validate());
}

TEST(AnchoringInferenceOptions, HoldsAnyMapMethodWithItsOptions) {
  AnchoringOptions o;
  o.inference = pgm::parse_solver_spec("lbp", {{"schedule", "residual"}, {"damping", "0.5"}});
  EXPECT_NO_THROW(o.validate());
  const AnchoringOptions copy = o;
  EXPECT_EQ(copy.inference.method(), pgm::Method::kLoopyBp);
  EXPECT_EQ(copy.inference.options_as<pgm::LoopyBpOptions>().damping, 0.5);
  EXPECT_EQ(copy.inference.options_as<pgm::LoopyBpOptions>().schedule, pgm::BpSchedule::kResidual);
  for (pgm::Method m : pgm::all_methods()) {
    if (!pgm::method_info(m).capabilities.map) continue;
    o.inference = pgm::SolverSpec(m);
    EXPECT_NO_THROW(o.validate()) << pgm::to_string(m);
  }
}

TEST(AnchoringInferenceOptions, ValidateRefusesOptionsTheMethodRejects) {
  AnchoringOptions o;
  o.inference = pgm::SolverSpec(pgm::Method::kIcm);
  o.inference.options_as<pgm::IcmOptions>().max_sweeps = 0;
  try {
    o.validate();
    ADD_FAILURE() << "max_sweeps = 0 accepted";
  } catch (const pgm::OptionsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("AnchoringOptions.inference"), std::string::npos) << what;
    EXPECT_NE(what.find("icm"), std::string::npos) << what;
    EXPECT_NE(what.find("max_sweeps"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace anchoring
