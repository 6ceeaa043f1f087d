#pragma once
// Subcommands of sbnav. Each takes the arguments after `sbnav`, argv[0] being its own name,
// and returns the process exit status: 0 success, 1 runtime failure, 2 bad usage or input.

#include <string>
#include <vector>

#include "sbnav/render/render.hpp"

namespace sbnav::cli {

int cmd_sim(int argc, char** argv);
int cmd_sweep(int argc, char** argv);
int cmd_sweep_plot(int argc, char** argv);  // sbnav sweep plot
int cmd_bound(int argc, char** argv);
int cmd_estimators(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_launch(int argc, char** argv);
int cmd_component(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_bag(int argc, char** argv);
int cmd_replay(int argc, char** argv);
int cmd_render(int argc, char** argv);
int cmd_soundspeed(int argc, char** argv);
int cmd_soundspeed_publish(int argc, char** argv);
int bench_record(int argc, char** argv);  // sbnav bench record
int bench_bridge(int argc, char** argv);  // sbnav bench bridge
int bag_prune(int argc, char** argv);     // sbnav bag prune
int bench_pf_aug(int argc, char** argv);  // sbnav bench pf_aug

/// Renders a bag into `out_dir` (sbnav render; sbnav run calls it too). Throws BagError and
/// RenderError.
int render_bag(const std::string& bag_path, const std::string& out_dir, const render::Options& opt,
               bool quiet);
/// Several bags of one mission (one per host) drawn as one scene; `stats_path` (if not empty)
/// receives each estimate's error statistics as JSON.
int render_bags(const std::vector<std::string>& bag_paths, const std::string& out_dir,
                const render::Options& opt, bool quiet, const std::string& stats_path);

}  // namespace sbnav::cli
