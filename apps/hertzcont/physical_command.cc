// hertzcont physical: the rig in SI units reduced to the dimensionless model.
#include <iostream>

#include "commands.h"
#include "hertzcont/core/check.h"

namespace hertzcont::app {
namespace {

class PhysicalCommand final : public Command {
 public:
  const char* name() const override { return "physical"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "reduce a rig in SI units to the model: k, k', z0, omega_N, f_N, zeta");
    rig_.Register(sub);
    sub->add_flag("--json", json_, "one JSON document on stdout");
    return sub;
  }

  int Run() override {
    const PhysicalRig rig = rig_.ToRig();
    const RigScales s = ReduceRig(rig);
    if (json_) {
      PrintJson(RigJson(rig, s));
      return kExitOk;
    }
    std::cout << "Rig: 2 sphere-plane contacts in series, R = " << Num(rig.sphere_radius * 1e3)
              << " mm, M = " << Num(rig.mass) << " kg, " << rig.sphere.name << " on "
              << rig.plane.name << ", "
              << (rig.constant == HertzConstant::kPaper ? "paper's printed constant"
                                                        : "Hertz's constant")
              << "\n";
    PrintTable({{"quantity", "value", "unit"},
                {"E*", Num(s.effective_modulus), "Pa"},
                {"k", Num(s.k), "N/m^1.5"},
                {"k'", Num(s.k_prime), "N/m^1.5"},
                {"Fs = M g", Num(s.static_load), "N"},
                {"z0", Num(s.z0 * 1e6), "um"},
                {"omega_N", Num(s.omega_n), "rad/s"},
                {"f_N", Num(s.f_n), "Hz"},
                {"zeta", Num(s.zeta), s.zeta_from_paper ? "(paper's C'' scaled)" : "(--damping)"}});
    return kExitOk;
  }

 private:
  RigArguments rig_;
};

}  // namespace

std::unique_ptr<Command> MakePhysicalCommand() { return std::make_unique<PhysicalCommand>(); }

}  // namespace hertzcont::app
