// The command-line contract of SPEC.md: bad input exits 2 with one line naming the value,
// non-convergence exits 3 and prints no numbers, --json is one parseable document.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/periodic/frequency_response.h"

namespace {

struct Result {
  int status;
  std::string out;
  std::string err;
};

Result RunCli(const std::string& arguments) {
  // ctest runs the tests of this file in parallel: each call has a stderr file of its own.
  std::string err_file = testing::TempDir() + "hertzcont_cli_XXXXXX";
  const int fd = mkstemp(err_file.data());
  close(fd);
  const std::string command = std::string(HERTZCONT_CLI) + " " + arguments + " 2>" + err_file;
  FILE* pipe = popen(command.c_str(), "r");
  Result r{-1, "", ""};
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  std::remove(err_file.c_str());
  return r;
}

int Lines(const std::string& s) {
  int lines = 0;
  for (char c : s) lines += c == '\n';
  return lines;
}

// The first fold up from omega_min (to 1) by harmonic balance (stopped there): the jump up
// of a curve whose small-amplitude branch keeps contact.
hertzcont::FrequencyResponse FirstFoldFromBelow(double sigma, double zeta, double omega_min = 0.9) {
  hertzcont::FrequencyResponseOptions hb;
  hb.omega_min = omega_min;
  hb.omega_max = 1.0;
  hb.stability = false;
  hb.continuation.stop_after_folds = 1;
  return hertzcont::HertzFrequencyResponse(sigma, zeta, hb);
}

struct BadInput {
  const char* arguments;
  const char* named;  // the offending value, which the one-line message must contain
};

TEST(Cli, BadInputExitsTwoWithOneLineNamingTheValue) {
  const BadInput cases[] = {
      {"backbone --alpha 1.6", "--alpha = 1.6"},
      {"backbone --alpha 0", "--alpha = 0"},
      {"backbone --alpha abc", "abc"},
      {"backbone --method euler", "euler"},
      {"backbone --frobnicate 3", "--frobnicate"},
      {"physical --radius -0.001", "--radius = -0.001"},
      {"physical --mass 0", "--mass = 0"},
      {"physical --damping -5", "--damping = -5"},
      {"physical --poisson 0.6", "--poisson = 0.6"},
      {"physical --youngs-plane -2e9", "--youngs-plane = -2e+09"},
      {"physical --hertz-constant twice", "twice"},
      {"physical --material unobtanium", "unobtanium"},
      {"simulate --zeta -0.1", "--zeta = -0.1"},
      {"simulate --sigma -0.01", "--sigma = -0.01"},
      {"simulate --omega 0", "--omega = 0"},
      {"simulate --periods 0", "--periods = 0"},
      {"simulate --samples-per-period 4", "--samples-per-period = 4"},
      {"simulate --samples-per-period 8", "--samples-per-period / 2 = 4): lower --harmonics"},
      {"simulate --steady-state --free", "--steady-state"},
      {"simulate --csv /nonexistent/dir/x.csv --periods 1", "/nonexistent/dir/x.csv"},
      {"frf --omega-min 1.1 --omega-max 1.0", "--omega-max = 1"},
      // The bound it is compared with, as given (17 digits had read 0.90000000000000002).
      {"frf --omega-min 0.9 --omega-max 0.9", "--omega-min = 0.9\n"},
      {"sweep --omega-min 0.9 --omega-max 0.8", "--omega-min = 0.9\n"},
      {"jumps --sigma-min 0.03 --sigma-max 0.03", "--sigma-min = 0.03\n"},
      {"contact-loss --zeta-min 0.05 --zeta-max 0.05", "--zeta-min = 0.05\n"},
      {"contact-loss --radius-min 0.009 --radius-max 0.009", "--radius-min = 0.009\n"},
      {"frf --sigma -0.01", "--sigma = -0.01"},
      {"frf --zeta 0", "--zeta = 0"},
      {"frf --harmonics 0", "--harmonics = 0"},
      {"jumps --harmonics 200", "--max-harmonics = 128 must lie in [--harmonics = 200, 4096]"},
      {"frf --plot curve.pdf", "curve.pdf"},
      {"frf --method collocation", "collocation"},
      {"frf --period-doubled", "--period-doubled"},
      {"frf --method shooting --no-stability --period-doubled", "--period-doubled"},
      {"jumps --sigma-min 0.01", "--sigma-max"},
      {"jumps --sigma-min 0.02 --sigma-max 0.01", "--sigma-max = 0.01"},
      {"jumps --sigma-min -0.01 --sigma-max 0.01", "--sigma-min = -0.01"},
      {"jumps --sigma 0.01 --sigma-min 0.01 --sigma-max 0.02", "--sigma"},
      {"jumps --zeta-min 0.002", "--zeta-max"},
      {"jumps --zeta-min 0.002 --zeta-max 0.008 --sigma-min 0.01 --sigma-max 0.02", "one range"},
      {"jumps --zeta-min 0.002 --zeta-max 0.008 --method shooting", "shooting"},
      {"contact-loss --zeta -0.005", "--zeta = -0.005"},
      {"contact-loss --omega-min 1.0 --omega-max 0.9", "--omega-max = 0.9"},
      {"contact-loss --sigma-max 0", "--sigma-max = 0"},
      {"contact-loss --sigma-max 0.01", "--sigma-max = 0.01 lies below the boundary"},
      {"contact-loss --method collocation", "collocation"},
      {"contact-loss --plot plane.pdf", "plane.pdf"},
      {"contact-loss --zeta-min 0.01", "--zeta-max"},
      {"contact-loss --radius-min 0.01", "--radius-max"},
      {"contact-loss --radius-min 0.01 --radius-max 0.005", "--radius-max = 0.005"},
      {"contact-loss --radius-min 0.005 --radius-max 0.01 --zeta 0.01", "--zeta"},
      {"contact-loss --zeta-min 0.01 --zeta-max 0.005", "--zeta-max = 0.005"},
      {"contact-loss --zeta-min 0.004 --zeta-max 0.005 --threads 0", "--threads = 0"},
      {"contact-loss --threads 2", "--threads applies to the maps"},
      {"simulate --tolerance -1", "--tolerance applies to --steady-state only"},
      {"simulate --max-periods 5", "--max-periods applies to --steady-state only"},
      {"simulate --steady-state --periods 3", "--periods sets a transient's length"},
      {"simulate --free --sigma 0.1", "--sigma cannot be combined with --free"},
      {"simulate --free --omega 0.9", "--omega cannot be combined with --free"},
      {"contact-loss --zeta-min 0.004 --zeta-max 0.005 --zeta-steps 1", "--zeta-steps = 1"},
      {"jumps --tolerance 0", "--tolerance = 0"},
      {"frf --method shooting --segments 0", "--segments = 0"},
      {"frf --segments 4", "--segments = 4"},
      {"floquet --sigma 0.013 --zeta 0.005", "--omega"},
      {"floquet --omega 0.95 --method hb", "--method = hb"},
      {"floquet --omega 0.95 --harmonics 20", "--harmonics: floquet solves by shooting"},
      {"floquet --omega 0.95 --fixed-harmonics", "--fixed-harmonics: floquet solves by shooting"},
      {"floquet --omega 0.95 --sampled-damping", "--sampled-damping: floquet solves by shooting"},
      {"floquet --omega 1.6 --omega-max 1.5", "--omega-max = 1.5"},
      {"floquet --omega 0.97 --omega-min 0.98", "--omega-min = 0.98"},
      {"", "subcommand"},
  };
  for (const BadInput& c : cases) {
    const Result r = RunCli(c.arguments);
    EXPECT_EQ(r.status, 2) << c.arguments << "\n" << r.err;
    EXPECT_NE(r.err.find(c.named), std::string::npos) << c.arguments << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << c.arguments << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.arguments;
  }
}

// Only the named subcommand is registered for a run (main.cc): the top-level help must
// still list them all, each must still parse its own options, and an unknown name must
// still be refused.
TEST(Cli, HelpListsEverySubcommandAndEachParsesItsOwnOptions) {
  const Result top = RunCli("--help");
  EXPECT_EQ(top.status, 0);
  for (const char* name : {"physical", "backbone", "frf", "jumps", "floquet", "contact-loss",
                           "sweep", "simulate"}) {
    EXPECT_NE(top.out.find(std::string("  ") + name + " "), std::string::npos) << name;
    const Result help = RunCli(std::string(name) + " --help");
    EXPECT_EQ(help.status, 0) << name;
    EXPECT_NE(help.out.find(std::string("Usage: ") + HERTZCONT_CLI + " " + name), std::string::npos)
        << name << ": " << help.out;
    EXPECT_NE(help.out.find("--json"), std::string::npos) << name;
  }
  const Result unknown = RunCli("frof");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_EQ(Lines(unknown.err), 1) << unknown.err;
  EXPECT_EQ(RunCli("jumps --no-such-option").status, 2);
}

TEST(Cli, NonConvergenceExitsThreeAndPrintsNoNumbers) {
  const Result r = RunCli("simulate --steady-state --max-periods 3 --json");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("not converged"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  // Harmonic balance stalling on the bouncing resonance (sigma = 0.03), when asked for by
  // name, says what works there.
  const Result hb = RunCli("jumps --sigma 0.03 --zeta 0.005 --method hb");
  EXPECT_EQ(hb.status, 3) << hb.err;
  EXPECT_NE(hb.err.find("use --method shooting"), std::string::npos) << hb.err;
  EXPECT_TRUE(hb.out.empty());
}

TEST(Cli, BackboneJsonCarriesFullPrecision) {
  const Result r = RunCli("backbone --alpha 0.3 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "exact");
  // The printed number must round-trip to the library's double exactly.
  EXPECT_EQ(j["omega0"].get<double>(), hertzcont::ExactBackbone(0.3).omega0);
  EXPECT_EQ(j["eta_max"].get<double>(), hertzcont::ExactBackbone(0.3).eta_max);
}

TEST(Cli, BackboneMethodsAgreeWithinTheirAccuracy) {
  // cvode against exact: 1e-9 (tests/ode); multiple scales: O(alpha^3) = 2e-3 alpha^3.
  const auto omega = [](const std::string& method) {
    const Result r = RunCli("backbone --alpha 0.6 --json --method " + method);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["omega0"].get<double>();
  };
  const double exact = omega("exact");
  EXPECT_NEAR(omega("cvode"), exact, 1e-9);
  EXPECT_NEAR(omega("multiple-scales"), exact, 3e-3 * 0.216);
  // shooting and hb: tests/periodic/backbone_test.cc bounds.
  EXPECT_NEAR(omega("shooting"), exact, 1e-10);
  EXPECT_NEAR(omega("hb"), exact, 1e-10);
}

TEST(Cli, PhysicalJsonHasTheSpecKeys) {
  const Result r = RunCli("physical --radius 0.005 --damping 208 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"k", "k_prime", "z0", "omega_n", "f_n", "zeta"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  // zeta = C'' / (2 M omega_N) with the reported omega_N.
  EXPECT_NEAR(j["zeta"].get<double>(), 208.0 / (2 * 10.4 * j["omega_n"].get<double>()), 1e-15);
}

TEST(Cli, SimulateMarksContactLossEventsInTheCsv) {
  const std::string csv = testing::TempDir() + "hertzcont_cli_flight_" + std::to_string(getpid()) + ".csv";
  const Result r = RunCli("simulate --sigma 0.5 --zeta 0.05 --omega 0.8 --periods 30 --csv " + csv +
                       " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["contact_loss"].get<bool>());
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "tau,eta,eta_dot,load,contact,event");
  int losses = 0, recontacts = 0;
  while (std::getline(in, line)) {
    losses += line.find(",contact-loss") != std::string::npos;
    recontacts += line.find(",recontact") != std::string::npos;
  }
  EXPECT_GT(losses, 0);
  EXPECT_EQ(static_cast<size_t>(losses + recontacts), j["events"].size());
}

TEST(Cli, JumpsJsonGivesBothFoldsWithTheirDirections) {
  const Result r = RunCli("jumps --sigma 0.013 --zeta 0.005 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["folds"].size(), 2u);
  EXPECT_EQ(j["folds"][0]["jump"], "down");
  EXPECT_EQ(j["folds"][1]["jump"], "up");
  // AUTO-07p (data/reference/public_checks.json): 0.956378235770 and 0.983393310361.
  EXPECT_NEAR(j["folds"][0]["omega"].get<double>(), 0.956378235770, 1e-11);
  EXPECT_NEAR(j["folds"][1]["omega"].get<double>(), 0.983393310361, 1e-11);
  // The search came down from 1.05: sqrt(1 + 2 sigma) = 1.013, where the linear amplitude
  // would reach 1/2, lies below the window's floor.
  EXPECT_EQ(j["omega_min"].get<double>(), 0.2);
  EXPECT_EQ(j["omega_max"].get<double>(), 1.05);
  // The path's tolerance (100 x --tolerance, at most 1e-3) never falls below --tolerance.
  EXPECT_EQ(RunCli("jumps --sigma 0.013 --zeta 0.005 --tolerance 5e-3").status, 0);
  for (const auto& fold : j["folds"]) {
    for (const char* key : {"omega", "eta_min", "eta_max", "ft_rms", "jump"}) {
      EXPECT_TRUE(fold.contains(key)) << key;
    }
  }
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(Cli, JumpsFarAboveContactLossGivesTheJumpUpAndSaysWhereTheJumpDownIs) {
  // sigma = 0.03 and 0.022, zeta = 0.005 (2.3 and 1.7 sigma_star): the bouncing resonance
  // leans past omega = 0.2 without folding back, so only the small-amplitude branch's jump up
  // lies in the window. At sigma = 0.022 the orbit flies for nine tenths of its period by
  // omega = 0.23, its state at the section reaching |eta| ~ 70, and the residual's noise
  // (relative to the state) 3e-8: against an absolute 1e-9 the corrector stalled there and
  // the run exited 3, until the tolerance was made relative (Shooting::ToleranceScale).
  for (const char* sigma : {"0.03", "0.022"}) {
    const Result r =
        RunCli(std::string("jumps --sigma ") + sigma + " --zeta 0.005 --method shooting --json");
    ASSERT_EQ(r.status, 0) << sigma << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["folds"].size(), 1u) << sigma;
    EXPECT_EQ(j["folds"][0]["jump"], "up");
    EXPECT_NE(j["note"].get<std::string>().find("jump down lies below"), std::string::npos);
    // That fold's orbit keeps contact (eta_min = -0.75), where harmonic balance is exact to
    // its truncation: the same fold by HB, independently (measured 1.6e-12 apart at 0.03;
    // bound 1e-8).
    const hertzcont::FrequencyResponse h = FirstFoldFromBelow(std::stod(sigma), 0.005);
    ASSERT_EQ(h.folds.size(), 1u) << h.BriefReport();
    EXPECT_NEAR(j["folds"][0]["omega"].get<double>(), h.folds[0].omega, 1e-8) << sigma;
    EXPECT_GT(j["folds"][0]["eta_min"].get<double>(), -1.5);
  }
}

TEST(Cli, JumpsFarAboveContactLossSkipsTheSuperharmonicLoops) {
  // sigma = 0.2, zeta = 0.005: the 1:2 superharmonic resonance puts a loop of two folds on
  // the small-amplitude branch (0.49395 and 0.49415), below the resonance's jump up. The
  // first fold from omega = 0.4 is that loop's (checked here by harmonic balance, whose
  // orbits keep contact there); jumps had reported it as the jump up.
  const Result r = RunCli("jumps --sigma 0.2 --zeta 0.005 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["folds"].size(), 1u);
  EXPECT_EQ(j["folds"][0]["jump"], "up");
  const hertzcont::FrequencyResponse loop = FirstFoldFromBelow(0.2, 0.005, 0.4);
  ASSERT_EQ(loop.folds.size(), 1u) << loop.BriefReport();
  EXPECT_LT(loop.folds[0].omega, 0.5);
  // From above the loop the first fold is the resonance's, where the orbit keeps contact
  // (eta_min = -1.31) and harmonic balance is exact to its truncation: the same fold as the
  // CLI's by shooting (measured equal to 12 digits, 0.879544426743; bound 1e-8).
  const hertzcont::FrequencyResponse primary = FirstFoldFromBelow(0.2, 0.005, 0.55);
  ASSERT_EQ(primary.folds.size(), 1u) << primary.BriefReport();
  EXPECT_NEAR(j["folds"][0]["omega"].get<double>(), primary.folds[0].omega, 1e-8);
  EXPECT_GT(j["folds"][0]["eta_min"].get<double>(), -1.5);
}

TEST(Cli, FrfSaysWhenShootingWasRetriedAtAFinerIntegratorTolerance) {
  // Harmonic balance hands over to shooting, whose corrector fails at rtol 1e-11 on the
  // far-flying branch (Shooting.ACorrectorFailureAtTheIntegratorsNoiseIsRetriedFiner): the
  // run completes at 1e-12, and its note says both.
  const Result r = RunCli("frf --sigma 0.008 --zeta 0.002 --omega-min 0.5 --omega-max 1.3 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "shooting");
  const std::string note = j["note"].get<std::string>();
  EXPECT_NE(note.find("traced by shooting instead"), std::string::npos) << note;
  EXPECT_NE(note.find("shooting retried at integrator rtol = 1e-12"), std::string::npos) << note;
}

TEST(Cli, JumpsLocusMeetsAtTheCusp) {
  const Result r = RunCli("jumps --zeta 0.005 --sigma-min 0.005 --sigma-max 0.012 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["cusp"].is_object());
  int down = 0, up = 0;
  for (const auto& p : j["locus"]) {
    if (p.contains("jump")) (p["jump"] == "down" ? down : up) += 1;
    EXPECT_GE(p["sigma"].get<double>(), j["cusp"]["sigma"].get<double>() - 1e-12);
  }
  EXPECT_GE(down, 3);
  EXPECT_GE(up, 3);
  // Same as the library's locus (tests/periodic/contact_loss_test.cc), printed in full.
  EXPECT_NEAR(j["cusp"]["omega"].get<double>(), 0.99153340, 1e-7);
  // The same cusp from the locus in damping at the cusp's forcing.
  const Result damping = RunCli("jumps --sigma " + nlohmann::json(j["cusp"]["sigma"]).dump() +
                                " --zeta-min 0.003 --zeta-max 0.007 --json");
  ASSERT_EQ(damping.status, 0) << damping.err;
  const auto d = nlohmann::json::parse(damping.out);
  EXPECT_EQ(d["parameter"], "zeta");
  EXPECT_NEAR(d["cusp"]["zeta"].get<double>(), 0.005, 1e-8);
  // Below the cusp there is nothing to trace, which is an answer, not a failure.
  const Result below = RunCli("jumps --zeta 0.005 --sigma-min 0.001 --sigma-max 0.003 --json");
  ASSERT_EQ(below.status, 0) << below.err;
  const auto none = nlohmann::json::parse(below.out);
  EXPECT_TRUE(none["locus"].empty());
  EXPECT_TRUE(none["cusp"].is_null());
  EXPECT_FALSE(none["note"].get<std::string>().empty());
}

TEST(Cli, ContactLossInAWindowAwayFromThePeakSaysWhereSigmaStarLies) {
  // tests/periodic/contact_loss_test.cc checks these boundaries by shooting; here the CLI
  // says that omega_star lies outside the window, or that the window has no boundary.
  const Result above = RunCli("contact-loss --omega-min 1.0 --omega-max 1.2");
  ASSERT_EQ(above.status, 0) << above.err;
  EXPECT_NE(above.out.find("note: omega_star lies outside the window"), std::string::npos)
      << above.out;
  const Result rig = RunCli("contact-loss --json");
  const Result above_json = RunCli("contact-loss --omega-min 1.0 --omega-max 1.2 --json");
  ASSERT_EQ(rig.status, 0) << rig.err;
  ASSERT_EQ(above_json.status, 0) << above_json.err;
  const auto j = nlohmann::json::parse(above_json.out);
  EXPECT_NEAR(j["sigma_star"].get<double>(),
              nlohmann::json::parse(rig.out)["sigma_star"].get<double>(),
              1e-11);  // the same minimum, each extrapolated to ~1e-13
  ASSERT_FALSE(j["boundary"].empty());
  for (const auto& p : j["boundary"]) EXPECT_GE(p["omega"].get<double>(), 1.0);
  EXPECT_FALSE(j["omega_star_in_window"].get<bool>());
  EXPECT_TRUE(nlohmann::json::parse(rig.out)["omega_star_in_window"].get<bool>());
  const Result high = RunCli("contact-loss --omega-min 1.5 --omega-max 3");
  ASSERT_EQ(high.status, 0) << high.err;
  EXPECT_NE(high.out.find("note: no contact loss in the window for sigma <= --sigma-max = 1"),
            std::string::npos)
      << high.out;
}

TEST(Cli, AFoldLocusInContactLossByHarmonicBalanceSaysWhatToDo) {
  // The rig's zeta = 0.0086: sigma_star ~ 0.023, and from sigma = 0.05 the orbits impact.
  // From 0.1 to 1 harmonic balance's search fails before its locus starts (Newton does not
  // converge at lambda = 0.6, the orbits deep in contact loss).
  const Result in_sigma = RunCli("jumps --sigma-min 0.1 --sigma-max 1");
  EXPECT_EQ(in_sigma.status, 3) << in_sigma.err;
  EXPECT_NE(in_sigma.err.find("use --method shooting"), std::string::npos) << in_sigma.err;
  EXPECT_TRUE(in_sigma.out.empty());
  // In zeta, harmonic balance with the switched damping force sampled (--sampled-damping)
  // fails past 0.77 in omega; with the clamped damping it traces the locus through.
  const Result in_zeta =
      RunCli("jumps --zeta-min 0.0005 --zeta-max 0.001 --sigma 0.013 --sampled-damping");
  EXPECT_EQ(in_zeta.status, 3) << in_zeta.err;
  EXPECT_NE(in_zeta.err.find("raise --zeta-min"), std::string::npos) << in_zeta.err;
}

TEST(Cli, FrfStartingWhereTheLinearGuessFailsSaysHowItStarted) {
  // Inside the softened resonance the linear response is no start for Newton: this had
  // exited 3 ("initial point did not converge"); the orbit itself is checked against CVODE
  // in FrequencyResponse.AStartTheLinearGuessMissesIsReachedByRaisingTheForcing.
  const Result r = RunCli(
      "frf --sigma 0.02 --zeta 0.005 --omega-min 0.98 --omega-max 1.2 --no-stability --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NE(j["note"].get<std::string>().find("raising the forcing from zero"), std::string::npos)
      << j["note"];
  EXPECT_EQ(j["points"].front()["omega"].get<double>(), 0.98);
  EXPECT_TRUE(j["started_by_forcing_ramp"].get<bool>());
  // Where the linear guess serves, nothing is said.
  const Result plain = RunCli("frf --sigma 0.02 --zeta 0.005 --no-stability --json");
  ASSERT_EQ(plain.status, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_EQ(p["note"].get<std::string>().find("raising"), std::string::npos);
  EXPECT_FALSE(p["started_by_forcing_ramp"].get<bool>());
}

TEST(Cli, FrfWithoutAHarmonicBalanceStartTracesByShooting) {
  // From omega = 0.96 down at sigma = 0.1, zeta = 0.005 the orbit bounces, and harmonic
  // balance with the switched damping force sampled (--sampled-damping) finds no start at all
  // (it had exited 3, leaving the shooting fallback unused). With the clamped damping, the
  // default, its ramp of the forcing reaches the orbit.
  const Result r = RunCli(
      "frf --from-above --sigma 0.1 --zeta 0.005 --omega-min 0.9 --omega-max 0.96 --no-stability "
      "--sampled-damping --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "shooting");
  EXPECT_NE(j["note"].get<std::string>().find("found no orbit"), std::string::npos) << j["note"];
  // --method hb asked for explicitly is kept, and its failure names the ramp.
  const Result hb = RunCli(
      "frf --method hb --from-above --sigma 0.1 --zeta 0.005 --omega-min 0.9 --omega-max 0.96 "
      "--sampled-damping");
  EXPECT_EQ(hb.status, 3);
  EXPECT_NE(hb.err.find("raising the forcing"), std::string::npos) << hb.err;
  const Result clamped = RunCli(
      "frf --method hb --from-above --sigma 0.1 --zeta 0.005 --omega-min 0.9 --omega-max 0.96 "
      "--no-stability --json");
  ASSERT_EQ(clamped.status, 0) << clamped.err;
  EXPECT_EQ(nlohmann::json::parse(clamped.out)["method"], "hb");
}

TEST(Cli, FrfWarnsWhenItsCurveEndsShortOfItsBound) {
  // sigma = 0.4, zeta = 0.02 from 1.2 down by harmonic balance with the switched damping
  // force sampled (--sampled-damping): the last step leaves the window past 0.7, but no orbit
  // is reachable on the bound itself (the sampled switch's jumps deep in contact loss, 128
  // harmonics): the curve ends at 0.7022, and says so. (With the clamped damping it lands.)
  const Result r = RunCli(
      "frf --sigma 0.4 --zeta 0.02 --omega-min 0.7 --omega-max 1.2 --from-above --no-stability "
      "--sampled-damping --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double end = j["points"].back()["omega"].get<double>();
  EXPECT_GT(end, 0.7);
  EXPECT_LT(end, 0.705);
  bool said = false;
  for (const auto& w : j["warnings"]) {
    const std::string text = w.get<std::string>();
    said = said || (text.find("the curve ends at omega = 0.70") == 0 &&
                    text.find("short of it") != std::string::npos &&
                    text.find("--method shooting is exact there") != std::string::npos);
  }
  EXPECT_TRUE(said) << j["warnings"];
  // A curve that lands on its bound says nothing of the kind.
  const Result landed = RunCli(
      "frf --sigma 0.4 --zeta 0.02 --omega-min 0.7 --omega-max 1.2 --from-above --no-stability "
      "--json");
  ASSERT_EQ(landed.status, 0) << landed.err;
  const nlohmann::json quiet = nlohmann::json::parse(landed.out);  // alive through the loop
  for (const auto& w : quiet["warnings"]) {
    EXPECT_EQ(w.get<std::string>().find("the curve ends at"), std::string::npos) << w;
  }
}

TEST(Cli, FrfWarnsThatHarmonicBalanceIsApproximateWhereTheContactOpens) {
  // The rig's curve loses contact near its jump-down fold; harmonic balance's error there
  // (~1e-6 at H = 128 against shooting) is far above its truncation estimate, and the
  // warning says so and where the exact values are. Shooting's curve warns of nothing.
  const Result r = RunCli("frf --no-stability --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  bool said = false;
  for (const auto& w : j["warnings"]) {
    const std::string text = w.get<std::string>();
    said = said ||
           (text.find("contact loss on ") == 0 && text.find("understates") != std::string::npos &&
            text.find("--method shooting") != std::string::npos);
  }
  EXPECT_TRUE(said) << j["warnings"];
  const Result exact = RunCli("frf --no-stability --method shooting --json");
  ASSERT_EQ(exact.status, 0) << exact.err;
  const nlohmann::json e = nlohmann::json::parse(exact.out);
  for (const auto& w : e["warnings"]) {
    EXPECT_EQ(w.get<std::string>().find("contact loss on "), std::string::npos) << w;
  }
}

TEST(Cli, FrfTracesTheBranchFromTheOtherEndWhenItsBranchTurnsBack) {
  // sigma = 0.3 at the rig's zeta: the branch from omega = 0.6 impacts, folds at 0.836 and
  // returns to 0.6. The rest of [0.6, 2.5] lies on the branch from 2.5 down, which frf traces
  // too (it had left that part untraced, and then only warned of it).
  const std::string csv =
      testing::TempDir() + "hertzcont_turn_" + std::to_string(getpid()) + ".csv";
  const std::string plot =
      testing::TempDir() + "hertzcont_turn_" + std::to_string(getpid()) + ".png";
  const Result both =
      RunCli("frf --sigma 0.3 --omega-min 0.6 --omega-max 2.5 --no-stability --json --csv " + csv +
             " --plot " + plot);
  ASSERT_EQ(both.status, 0) << both.err;
  EXPECT_EQ(both.err, "");  // gnuplot drew both branches without a complaint
  std::ifstream png(plot, std::ios::binary);
  char signature[8] = {};
  png.read(signature, 8);
  EXPECT_EQ(std::string(signature + 1, 3), "PNG");
  std::remove(plot.c_str());
  const auto j = nlohmann::json::parse(both.out);
  ASSERT_GE(j["points"].size(), 10u);
  EXPECT_EQ(j["points"].front()["omega"].get<double>(), 0.6);
  EXPECT_EQ(j["points"].back()["omega"].get<double>(), 0.6);
  ASSERT_TRUE(j.contains("other_branch")) << both.out.substr(0, 400);
  const auto& other = j["other_branch"];
  EXPECT_EQ(other["traced_from"], "omega_max");
  EXPECT_EQ(other["method"], "hb");  // harmonic balance runs this one through
  EXPECT_EQ(other["note"], "");
  const auto& points = other["points"];
  ASSERT_GE(points.size(), 10u);
  EXPECT_EQ(points.front()["omega"].get<double>(), 2.5);
  EXPECT_EQ(points.back()["omega"].get<double>(), 0.6);
  for (const auto* warnings : {&j["warnings"], &other["warnings"]}) {
    for (const auto& w : *warnings) {
      EXPECT_EQ(w.get<std::string>().find("turned back"), std::string::npos) << w;
    }
  }
  // Far above resonance the response is the linear one to O(sigma^2): half its swing about
  // sigma / |1 - omega^2| = 0.0571 at omega = 2.5.
  const double swing =
      points.front()["eta_max"].get<double>() - points.front()["eta_min"].get<double>();
  EXPECT_NEAR(0.5 * swing, 0.3 / 5.25, 0.005);
  // The CSV holds both branches, numbered in its last column.
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "branch");
  size_t rows[3] = {0, 0, 0};
  while (std::getline(in, line)) {
    const int branch = std::stoi(line.substr(line.rfind(',') + 1));
    ASSERT_TRUE(branch == 1 || branch == 2) << line;
    ++rows[branch];
  }
  EXPECT_EQ(rows[1], j["points"].size());
  EXPECT_EQ(rows[2], points.size());
  std::remove(csv.c_str());

  // --from-above starts on the second branch, which reaches --omega-min: one branch, the same.
  const Result above =
      RunCli("frf --sigma 0.3 --omega-min 0.6 --omega-max 2.5 --no-stability --from-above --json");
  ASSERT_EQ(above.status, 0) << above.err;
  const auto a = nlohmann::json::parse(above.out);
  EXPECT_FALSE(a.contains("other_branch"));
  ASSERT_EQ(a["points"].size(), points.size());
  EXPECT_EQ(a["points"].back()["eta_min"], points.back()["eta_min"]);
}

TEST(Cli, ContactLossGivesSigmaStarTheBoundaryAndAPlot) {
  const std::string plot = ::testing::TempDir() + "plane.png";
  const Result r = RunCli("contact-loss --zeta 0.005 --omega-min 0.9 --omega-max 1.0 --json --plot " + plot);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"sigma_star", "omega_star", "boundary"}) EXPECT_TRUE(j.contains(key)) << key;
  // The library value (HB) of tests/periodic/contact_loss_test.cc, to its printed digits.
  EXPECT_NEAR(j["sigma_star"].get<double>(), 0.0132976669, 1e-9);
  double lowest = 1.0;
  for (const auto& p : j["boundary"]) lowest = std::min(lowest, p["sigma"].get<double>());
  EXPECT_NEAR(lowest, j["sigma_star"].get<double>(), 1e-6);  // the minimum lies between points
  std::ifstream png(plot, std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  // The map: sigma_star grows with zeta, and is the same on one or two threads.
  const Result one = RunCli("contact-loss --zeta-min 0.004 --zeta-max 0.006 --zeta-steps 3 --threads 1 --json");
  const Result two = RunCli("contact-loss --zeta-min 0.004 --zeta-max 0.006 --zeta-steps 3 --threads 2 --json");
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_EQ(nlohmann::json::parse(one.out)["map"], nlohmann::json::parse(two.out)["map"]);
  // More threads asked for than the map has values: it reports those it ran on.
  const Result many =
      RunCli("contact-loss --zeta-min 0.004 --zeta-max 0.006 --zeta-steps 3 --threads 64 --json");
  ASSERT_EQ(many.status, 0) << many.err;
  EXPECT_EQ(nlohmann::json::parse(many.out)["threads"].get<int>(), 3);
  EXPECT_EQ(nlohmann::json::parse(many.out)["map"], nlohmann::json::parse(one.out)["map"]);
  const auto map = nlohmann::json::parse(one.out)["map"];
  ASSERT_EQ(map.size(), 3u);
  EXPECT_LT(map[0]["sigma_star"].get<double>(), map[2]["sigma_star"].get<double>());
  // Over radii, the middle one (9 mm) is the embedded rig: the same sigma_star as its own run.
  const Result radii = RunCli("contact-loss --radius-min 0.006 --radius-max 0.012 --radius-steps 3 --json");
  const Result rig = RunCli("contact-loss --omega-min 0.9 --omega-max 1.0 --json");
  ASSERT_EQ(radii.status, 0) << radii.err;
  ASSERT_EQ(rig.status, 0) << rig.err;
  const auto by_radius = nlohmann::json::parse(radii.out)["map"];
  ASSERT_EQ(by_radius.size(), 3u);
  const auto embedded = nlohmann::json::parse(rig.out);
  // Both are HB at the default truncation: sigma_star to ~1e-9 relative (bench_contact_loss).
  EXPECT_NEAR(by_radius[1]["sigma_star"].get<double>(), embedded["sigma_star"].get<double>(), 1e-10);
  EXPECT_NEAR(by_radius[1]["forcing_star_n"].get<double>(), embedded["forcing_star_n"].get<double>(), 1e-8);
}

// The omegas of a JSON events array's period doublings, in its order.
std::vector<double> PeriodDoublings(const nlohmann::json& events) {
  std::vector<double> omegas;
  for (const auto& e : events) {
    if (e["type"] == "period-doubling") omegas.push_back(e["omega"].get<double>());
  }
  return omegas;
}

TEST(Cli, FrfFollowsThePeriodTwoOrbitsBornOnTheBranchFromTheOtherEnd) {
  // sigma = 0.6 on [0.6, 2.1]: the branch from 0.6 turns back to it, and the 1:2 tongue's
  // two period doublings lie on the branch from 2.1, which frf traces as its second. Their
  // period-2 orbits are followed from there as from the first branch's (about 11 s).
  const Result r = RunCli(
      "frf --sigma 0.6 --zeta 0.01 --omega-min 0.6 --omega-max 2.1 "
      "--method shooting --period-doubled --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("other_branch"));
  std::vector<double> doublings = PeriodDoublings(j["other_branch"]["events"]);
  ASSERT_EQ(doublings.size(), 2u);
  const auto& branches = j["period_doubled_branches"];
  ASSERT_EQ(branches.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(branches[i]["born_at"].get<double>(), doublings[i]);
    EXPECT_EQ(branches[i]["on_branch"], 2);
    EXPECT_GE(branches[i]["points"].size(), 10u);
  }
  // The same two doublings as a curve traced on [1.9, 2.1] alone locates (another start,
  // other steps): 2.0232 and 1.9687, to the events' tolerance.
  const Result near = RunCli(
      "frf --sigma 0.6 --zeta 0.01 --omega-min 1.9 --omega-max 2.1 "
      "--method shooting --json");
  ASSERT_EQ(near.status, 0) << near.err;
  std::vector<double> alone = PeriodDoublings(nlohmann::json::parse(near.out)["events"]);
  ASSERT_EQ(alone.size(), 2u);
  std::sort(alone.begin(), alone.end());
  std::sort(doublings.begin(), doublings.end());
  for (size_t i = 0; i < 2; ++i) EXPECT_NEAR(doublings[i], alone[i], 1e-8) << i;
}

TEST(Cli, FrfFollowsThePeriodTwoOrbitsOfThe1To2Tongue) {
  // tests/periodic/shooting_test.cc checks these branches against CVODE; here the CLI carries
  // them: one per period doubling, the subcritical one unstable, the supercritical one stable.
  const Result r = RunCli("frf --sigma 0.6 --zeta 0.01 --omega-min 1.9 --omega-max 2.1 "
                          "--method shooting --max-step 0.02 --period-doubled --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::vector<double> doublings = PeriodDoublings(j["events"]);
  ASSERT_EQ(doublings.size(), 2u);
  const auto& branches = j["period_doubled_branches"];
  ASSERT_EQ(branches.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(branches[i]["born_at"].get<double>(), doublings[i]);
    ASSERT_GE(branches[i]["points"].size(), 10u);
    for (const auto& p : branches[i]["points"]) {
      EXPECT_EQ(p["stable"].get<bool>(), i == 1) << p["omega"];
    }
  }
}

TEST(Cli, APlotWithoutUnstableOrbitsSaysNothingOnStderr) {
  // A curve with no unstable point had its empty data set plotted all the same, and gnuplot's
  // "Skipping data file with no valid points" reached the user's terminal.
  const std::string plot =
      testing::TempDir() + "hertzcont_stable_" + std::to_string(getpid()) + ".png";
  const Result r =
      RunCli("frf --sigma 0.005 --zeta 0.05 --omega-min 0.5 --omega-max 0.7 --plot " + plot);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::ifstream png(plot, std::ios::binary);
  char signature[8] = {};
  png.read(signature, 8);
  EXPECT_EQ(std::string(signature + 1, 3), "PNG");
  std::remove(plot.c_str());
}

TEST(Cli, FrfJsonCsvAndPlot) {
  const std::string stem = testing::TempDir() + "hertzcont_frf_" + std::to_string(getpid());
  const Result r = RunCli("frf --sigma 0.013 --zeta 0.005 --omega-min 0.9 --omega-max 1.05 --json --csv " +
                          stem + ".csv --plot " + stem + ".png");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_GT(j["points"].size(), 10u);
  for (const auto& p : j["points"]) {
    for (const char* key : {"omega", "sigma", "zeta", "eta_min", "eta_max", "amp_h1", "ft_rms",
                            "stable", "multipliers", "contact_loss"}) {
      ASSERT_TRUE(p.contains(key)) << key;
    }
  }
  EXPECT_EQ(j["folds"].size(), 2u);
  EXPECT_TRUE(j["grazing"].empty());
  int fold_events = 0;
  for (const auto& e : j["events"]) fold_events += e["type"] == "fold";
  EXPECT_EQ(fold_events, 2);
  // The CSV has one row per point; the plot is a PNG (its signature).
  std::ifstream csv(stem + ".csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, static_cast<int>(j["points"].size()));
  std::ifstream png(stem + ".png", std::ios::binary);
  char signature[8] = {};
  png.read(signature, 8);
  EXPECT_EQ(std::string(signature + 1, 3), "PNG");
  std::remove((stem + ".csv").c_str());
  std::remove((stem + ".png").c_str());
}

TEST(Cli, FrfSaysOnWhichSideEachGrazingOrbitLosesContact) {
  // The paper's rig: its resonance loses contact between two grazing orbits, one on each
  // branch between the folds. Softening: the amplitude grows along both toward the jump-down
  // fold at the lower omega, so both lose contact below themselves.
  const std::string window = "frf --omega-min 0.9 --omega-max 1.0 --no-stability";
  const Result r = RunCli(window + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["grazing"].size(), 2u);
  for (const auto& g : j["grazing"]) EXPECT_EQ(g["contact_loss"], "below");
  const Result text = RunCli(window);
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("(contact lost below it on its branch)"), std::string::npos) << text.out;
}

TEST(Cli, JumpsByShootingAgreeWithHarmonicBalance) {
  // Two periodic solvers under the same continuation: their folds agree to 1e-9 (measured
  // 1.2e-10, docs/validation.md).
  const Result hb = RunCli("jumps --sigma 0.013 --zeta 0.005 --json");
  const Result shooting = RunCli("jumps --sigma 0.013 --zeta 0.005 --json --method shooting");
  ASSERT_EQ(hb.status, 0) << hb.err;
  ASSERT_EQ(shooting.status, 0) << shooting.err;
  const nlohmann::json a = nlohmann::json::parse(hb.out), b = nlohmann::json::parse(shooting.out);
  ASSERT_EQ(b["folds"].size(), 2u);
  EXPECT_EQ(b["method"], "shooting");
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(a["folds"][f]["jump"], b["folds"][f]["jump"]);
    EXPECT_NEAR(a["folds"][f]["omega"].get<double>(), b["folds"][f]["omega"].get<double>(), 1e-9);
  }
}

TEST(Cli, JumpsLocatesTheRigsJumpDownFoldByShootingWhereTheContactIsLost) {
  // The paper's rig (the default): its jump-down fold's orbit loses contact, where harmonic
  // balance locates it to its truncation's accuracy (measured 5.0e-7 from shooting's; with the
  // switched damping force sampled it had failed to, 1.1e-4 away). By default jumps locates it
  // again by shooting; the whole search by shooting is the independent check (measured
  // 2.5e-12 apart in omega; 1.9e-10 in eta_min, which is first order in where along the branch
  // the fold was located, omega only second: shooting's fold states spread by 1.1e-7 across
  // runs, so 1e-6).
  const Result refined = RunCli("jumps --json");
  const Result shooting = RunCli("jumps --json --method shooting");
  const Result plain = RunCli("jumps --json --no-refine");
  for (const Result* r : {&refined, &shooting, &plain}) ASSERT_EQ(r->status, 0) << r->err;
  const nlohmann::json a = nlohmann::json::parse(refined.out);
  const nlohmann::json b = nlohmann::json::parse(shooting.out);
  const nlohmann::json c = nlohmann::json::parse(plain.out);
  ASSERT_EQ(a["folds"].size(), 2u);
  ASSERT_EQ(b["folds"].size(), 2u);
  ASSERT_EQ(c["folds"].size(), 2u);
  const nlohmann::json& down = a["folds"][0];
  EXPECT_EQ(down["jump"], "down");
  EXPECT_TRUE(down["located"].get<bool>());
  EXPECT_EQ(down["refined_by"], "shooting");
  EXPECT_NEAR(down["omega"].get<double>(), b["folds"][0]["omega"].get<double>(), 1e-8);
  EXPECT_NEAR(down["eta_min"].get<double>(), b["folds"][0]["eta_min"].get<double>(), 1e-6);
  EXPECT_EQ(down["unrefined_omega"].get<double>(), c["folds"][0]["omega"].get<double>());
  // The jump up keeps contact: harmonic balance's own fold.
  EXPECT_FALSE(a["folds"][1].contains("refined_by"));
  EXPECT_EQ(a["folds"][1]["omega"].get<double>(), c["folds"][1]["omega"].get<double>());
  // No fold is left in contact loss by harmonic balance alone: nothing to warn about. Without
  // the refinement harmonic balance's own fold stands, 5e-7 from shooting's (bound 2e-6), and
  // the warning on its orbit in contact loss with it.
  EXPECT_TRUE(a["warnings"].empty());
  EXPECT_TRUE(c["folds"][0]["located"].get<bool>());
  EXPECT_FALSE(c["folds"][0].contains("refined_by"));
  EXPECT_NEAR(c["folds"][0]["omega"].get<double>(), b["folds"][0]["omega"].get<double>(), 2e-6);
  EXPECT_FALSE(c["warnings"].empty());
  // The text names both: shooting's fold, and harmonic balance's own (its search in contact
  // loss, unlocated, whose value depends on the path: 0.9184 and 0.91816 have been printed).
  const Result text = RunCli("jumps");
  ASSERT_EQ(text.status, 0) << text.err;
  const std::string said = "(located by shooting; harmonic balance: ";
  const size_t at = text.out.find(said);
  ASSERT_NE(at, std::string::npos) << text.out;
  EXPECT_NEAR(std::stod(text.out.substr(at + said.size())), down["unrefined_omega"].get<double>(),
              1e-8)
      << text.out;
}

TEST(Cli, JumpsFallsBackToShootingWhereHarmonicBalanceStallsInContactLoss) {
  // sigma = 0.016, zeta = 0.005: harmonic balance with the switched damping force sampled
  // (--sampled-damping) stalls at omega = 0.887, on its way down to the jump-down fold (0.862,
  // eta_min = -2.38). Without --method, jumps then traces the search by shooting and says so.
  // (With the clamped damping, the default, harmonic balance reaches the fold itself.)
  const Result r = RunCli("jumps --sigma 0.016 --zeta 0.005 --sampled-damping --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "shooting");
  EXPECT_NE(j["note"].get<std::string>().find("harmonic balance stalled at omega = 0.88"),
            std::string::npos)
      << j["note"];
  ASSERT_EQ(j["folds"].size(), 2u);
  EXPECT_EQ(j["folds"][0]["jump"], "down");
  EXPECT_TRUE(j["folds"][0]["located"].get<bool>());
  EXPECT_LT(j["folds"][0]["eta_min"].get<double>(), -1.5);
  // The jump up keeps contact: harmonic balance from below locates it independently
  // (smooth orbits; the two methods agree to 1e-9 there, Cli.JumpsByShootingAgree...).
  const hertzcont::FrequencyResponse h = FirstFoldFromBelow(0.016, 0.005);
  ASSERT_EQ(h.folds.size(), 1u) << h.BriefReport();
  EXPECT_NEAR(j["folds"][1]["omega"].get<double>(), h.folds[0].omega, 1e-8);
  // The text says it too.
  const Result text = RunCli("jumps --sigma 0.016 --zeta 0.005 --sampled-damping");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("Jumps (shooting)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("traced by shooting instead"), std::string::npos) << text.out;
}

TEST(Cli, FloquetListsTheCoexistingOrbitsWithTheirMultipliers) {
  // Between the folds of the benchmark curve three orbits coexist: two stable, one saddle.
  const Result r = RunCli("floquet --sigma 0.013 --zeta 0.005 --omega 0.97 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["orbits"].size(), 3u);
  EXPECT_TRUE(j["orbits"][0]["stable"].get<bool>());
  EXPECT_FALSE(j["orbits"][1]["stable"].get<bool>());
  EXPECT_TRUE(j["orbits"][2]["stable"].get<bool>());
  const double period = 2 * M_PI / 0.97;
  for (const auto& orbit : j["orbits"]) {
    // Liouville: |mu_1 mu_2| = exp(-2 zeta T) for an orbit in contact.
    const std::complex<double> m1(orbit["multipliers"][0][0], orbit["multipliers"][0][1]);
    const std::complex<double> m2(orbit["multipliers"][1][0], orbit["multipliers"][1][1]);
    EXPECT_NEAR(std::abs(m1 * m2), std::exp(-2 * 0.005 * period), 1e-9);
  }
  // The small stable orbit against the CVODE steady state reached from rest (independent:
  // time integration to 1e-9): 1e-7.
  const Result steady = RunCli("simulate --sigma 0.013 --zeta 0.005 --omega 0.97 --steady-state --json");
  ASSERT_EQ(steady.status, 0) << steady.err;
  const nlohmann::json s = nlohmann::json::parse(steady.out);
  EXPECT_NEAR(j["orbits"][0]["eta_min"].get<double>(), s["eta_min"].get<double>(), 1e-7);
  EXPECT_NEAR(j["orbits"][0]["eta_max"].get<double>(), s["eta_max"].get<double>(), 1e-7);
  EXPECT_NEAR(j["orbits"][0]["ft_rms"].get<double>(), s["ft_rms"].get<double>(), 1e-7);
}

TEST(Cli, FloquetAtAnOmegaOutsideTheDefaultRangeWidensIt) {
  // The traced range's defaults [0.6, 1.5] had made `floquet --omega 0.5` exit 2 over
  // options never given; they now widen around omega. One orbit there, stable, against the
  // CVODE steady state from rest (1e-7, as above).
  for (const char* omega : {"0.5", "2"}) {
    const Result r =
        RunCli(std::string("floquet --sigma 0.013 --zeta 0.005 --omega ") + omega + " --json");
    ASSERT_EQ(r.status, 0) << omega << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["orbits"].size(), 1u) << omega;
    EXPECT_TRUE(j["orbits"][0]["stable"].get<bool>());
    const Result steady = RunCli(std::string("simulate --sigma 0.013 --zeta 0.005 --omega ") +
                                 omega + " --steady-state --json");
    ASSERT_EQ(steady.status, 0) << steady.err;
    const nlohmann::json s = nlohmann::json::parse(steady.out);
    EXPECT_NEAR(j["orbits"][0]["eta_min"].get<double>(), s["eta_min"].get<double>(), 1e-7) << omega;
    EXPECT_NEAR(j["orbits"][0]["eta_max"].get<double>(), s["eta_max"].get<double>(), 1e-7) << omega;
  }
}

TEST(Cli, FrfWarnsOfATruncationAboveTheToleranceAndOfACurveCutShort) {
  // H capped at 12 where the benchmark curve's peak asks for 20: the truncation estimates
  // there exceed the 1e-9 asked for (measured up to 9.9e-8), and the run says so; uncapped,
  // every orbit is within 1e-9 and it does not.
  const auto warnings = [](const std::string& options) {
    const Result r = RunCli("frf --sigma 0.013 --zeta 0.005 --no-stability --json " + options);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out)["warnings"];
  };
  const nlohmann::json capped = warnings("--max-harmonics 12");
  ASSERT_EQ(capped.size(), 1u);
  EXPECT_NE(capped[0].get<std::string>().find("--max-harmonics = 12"), std::string::npos);
  EXPECT_TRUE(warnings("").empty());
  // Stopped by --max-points before the folds: no claim about the frequencies not reached.
  const Result shortened = RunCli("frf --sigma 0.013 --zeta 0.005 --no-stability --max-points 5");
  ASSERT_EQ(shortened.status, 0) << shortened.err;
  EXPECT_NE(shortened.out.find("no folds on the part traced"), std::string::npos);
  EXPECT_EQ(shortened.out.find("one orbit at each frequency"), std::string::npos);
  EXPECT_NE(shortened.out.find("warning: the curve stopped at --max-points = 5"),
            std::string::npos);
}

TEST(Cli, DefaultRunsArePaperRig) {
  const Result r = RunCli("physical --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["radius"].get<double>(), 9e-3);
  EXPECT_DOUBLE_EQ(j["mass"].get<double>(), 10.4);
  EXPECT_EQ(RunCli("backbone").status, 0);
}

}  // namespace
