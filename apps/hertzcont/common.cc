#include "common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "embedded_data.h"
#include "hertzcont/core/check.h"

namespace hertzcont::app {

void RequireOption(bool ok, const std::string& option, double value, const std::string& rule) {
  if (!ok) throw std::invalid_argument(option + " = " + FormatValue(value) + " must " + rule);
}

void RigArguments::Register(CLI::App* command) {
  command->add_option("--radius", radius, "sphere radius R (m)")->capture_default_str();
  command->add_option("--mass", mass, "moving mass M (kg)")->capture_default_str();
  command->add_option("--material", material,
                      "sphere material preset (100C6, 440C, Si3N4, WC, glass)")
      ->capture_default_str();
  command->add_option("--youngs", youngs, "sphere Young's modulus E (Pa), overrides --material");
  command->add_option("--poisson", poisson, "sphere Poisson ratio, overrides --material");
  command->add_option("--plane-material", plane_material, "plane material preset (default: the sphere's)");
  command->add_option("--youngs-plane", youngs_plane, "plane Young's modulus (Pa)");
  command->add_option("--poisson-plane", poisson_plane, "plane Poisson ratio");
  command->add_option("--hertz-constant", hertz_constant,
                      "contact constant: hertz (4/3 E* sqrt R) or paper (printed, 2x hertz)")
      ->check(CLI::IsMember({"hertz", "paper"}))
      ->capture_default_str();
  command->add_option("--damping", damping,
                      "total viscous damping C'' (kg/s); default: the paper's 208 kg/s at "
                      "2R = 12 mm scaled by R^(1/3)");
  command->add_option("--gravity", gravity, "gravity g (m/s^2)")->capture_default_str();
}

PhysicalRig RigArguments::ToRig() const {
  RequireOption(std::isfinite(radius) && radius > 0.0, "--radius", radius, "be > 0 (m)");
  RequireOption(std::isfinite(mass) && mass > 0.0, "--mass", mass, "be > 0 (kg)");
  RequireOption(std::isfinite(gravity) && gravity > 0.0, "--gravity", gravity, "be > 0 (m/s^2)");
  PhysicalRig rig;
  rig.sphere_radius = radius;
  rig.mass = mass;
  rig.gravity = gravity;
  rig.sphere = FindMaterial(material);
  rig.plane = plane_material.empty() ? rig.sphere : FindMaterial(plane_material);
  const auto elastic = [](Material* m, const std::optional<double>& e,
                          const std::optional<double>& nu, const std::string& e_name,
                          const std::string& nu_name) {
    if (e) {
      RequireOption(std::isfinite(*e) && *e > 0.0, e_name, *e, "be > 0 (Pa)");
      m->youngs_modulus = *e;
      m->name = "custom";
    }
    if (nu) {
      RequireOption(*nu > -1.0 && *nu < 0.5, nu_name, *nu, "lie in (-1, 0.5)");
      m->poisson_ratio = *nu;
      m->name = "custom";
    }
  };
  elastic(&rig.sphere, youngs, poisson, "--youngs", "--poisson");
  if (plane_material.empty() && !youngs_plane && !poisson_plane) {
    rig.plane = rig.sphere;  // identical materials unless told otherwise (the paper's case)
  }
  elastic(&rig.plane, youngs_plane, poisson_plane, "--youngs-plane", "--poisson-plane");
  rig.constant = hertz_constant == "paper" ? HertzConstant::kPaper : HertzConstant::kHertz;
  if (damping) {
    RequireOption(std::isfinite(*damping) && *damping >= 0.0, "--damping", *damping,
                  "be >= 0 (kg/s)");
    rig.damping = *damping;
  }
  return rig;
}

Material FindMaterial(const std::string& name) {
  const nlohmann::json data = nlohmann::json::parse(MaterialsJson());
  std::string known;
  for (const auto& m : data["materials"]) {
    const std::string preset = m["name"];
    bool match = preset == name;
    for (const auto& alias : m["aliases"]) match = match || alias == name;
    if (match) return Material{preset, m["youngs_modulus"], m["poisson_ratio"]};
    known += (known.empty() ? "" : ", ") + preset;
  }
  throw std::invalid_argument("--material = '" + name + "' is not a known preset (" + known + ")");
}

nlohmann::json RigJson(const PhysicalRig& rig, const RigScales& s) {
  nlohmann::json j{
      {"radius", rig.sphere_radius},
      {"mass", rig.mass},
      {"gravity", rig.gravity},
      {"sphere_material", rig.sphere.name},
      {"plane_material", rig.plane.name},
      {"hertz_constant", rig.constant == HertzConstant::kPaper ? "paper" : "hertz"},
      {"effective_modulus", s.effective_modulus},
      {"k", s.k},
      {"k_prime", s.k_prime},
      {"static_load", s.static_load},
      {"z0", s.z0},
      {"omega_n", s.omega_n},
      {"f_n", s.f_n},
      {"zeta", s.zeta},
      {"zeta_source", s.zeta_from_paper ? "paper C''=208 kg/s at 2R=12 mm, scaled by R^(1/3)"
                                        : "--damping"},
  };
  if (rig.damping) j["damping"] = *rig.damping;
  return j;
}

void PrintJson(const nlohmann::json& document) { std::cout << document.dump(2) << "\n"; }

std::string Num(double value, int digits) { return FormatDigits(value, digits); }

void PrintTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width;
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], row[c].size());
    }
  }
  for (const auto& row : rows) {
    std::string line;
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      line += c == 0 ? row[c] + pad : "  " + pad + row[c];  // names left, numbers right
    }
    std::cout << line << "\n";
  }
}

bool StderrIsTerminal() { return isatty(STDERR_FILENO) != 0; }

void RequirePlotPath(const std::string& p) {
  const bool known = p.size() > 4 && (p.substr(p.size() - 4) == ".png" || p.substr(p.size() - 4) == ".svg");
  if (!known) throw std::invalid_argument("--plot = '" + p + "' must end in .png or .svg");
}

}  // namespace hertzcont::app
