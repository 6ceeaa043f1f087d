// sbnav soundspeed: the effective (harmonic-mean) sound speed of a profile between two depths.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/estimator/sound_speed.hpp"

namespace sbnav::cli {

int cmd_soundspeed(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "publish") return cmd_soundspeed_publish(argc - 1, argv + 1);
  po::options_description desc("options");
  desc.add_options()("profile", po::value<std::string>()->required(),
                     "CSV file of depth_m,c_mps rows")(
      "depths", po::value<std::vector<double>>()->multitoken()->required(),
      "two depths A B (m, positive down)");
  po::positional_options_description pos;
  pos.add("profile", 1);
  const std::string usage =
      "sbnav soundspeed PROFILE.csv --depths A B\n       sbnav soundspeed publish PROFILE.csv --auv NAME (see publish --help)";
  auto p = parse_options(argc, argv, usage, desc, pos,
                         "Prints the effective sound speed of a straight acoustic path between "
                         "depths A and B:\nthe harmonic mean of c over depth, 1 / (integral of "
                         "1/c(z) dz / (B - A)), with c linear between\nthe profile's points and "
                         "constant beyond its ends; c(A) when A = B.\nExit status: 0 ok, 2 bad "
                         "usage or invalid profile.");
  if (p.exit_status) return *p.exit_status;
  const auto depths = p.vm["depths"].as<std::vector<double>>();
  if (depths.size() != 2) {
    std::cerr << "sbnav soundspeed: --depths takes two depths, got " << depths.size()
              << "\nusage: " << usage << "\n";
    return 2;
  }
  for (double d : depths) {
    if (!std::isfinite(d) || d < 0.0 || d > 11000.0) {
      std::cerr << "sbnav soundspeed: depth " << d << " m is outside [0, 11000] m\n";
      return 2;
    }
  }
  try {
    const estimator::SoundSpeedProfile profile = estimator::load_profile_csv(p.vm["profile"].as<std::string>());
    const double a = depths[0], b = depths[1];
    std::printf(
        "%.3f m/s  effective (harmonic mean) between %g m and %g m; c(%g m) = %.3f, "
        "c(%g m) = %.3f m/s\n",
        profile.effective_mps(a, b), a, b, a, profile.c_at(a), b, profile.c_at(b));
  } catch (const estimator::ProfileError& e) {
    std::cerr << "sbnav soundspeed: invalid profile: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace sbnav::cli
