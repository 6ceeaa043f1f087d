// sbnav bag: record, play, info, cat, recover, filter (prune: cmd_bag_prune.cpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <vector>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <thread>

#include <sstream>
#include <yaml-cpp/yaml.h>

#include "bridge_component.hpp"
#include "commands.hpp"
#include "options.hpp"
#include "sbnav/common/version.hpp"
#include "sbnav/recorder/mcap/bag_info.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/mcap/recover.hpp"
#include "sbnav/recorder/dds/player.hpp"
#include "sbnav/recorder/dds/recorder.hpp"
#include "sbnav/recorder/schema/cdr.hpp"
#include "sbnav/sim/mission.hpp"

namespace sbnav::cli {
namespace {

std::atomic<bool> g_bag_stop{false};
void on_bag_signal(int) { g_bag_stop = true; }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_bag_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: sbnav bag <command> [options]   (sbnav bag <command> --help)\n\n"
               "commands:\n"
               "  record   record DDS topics into an MCAP bag (until SIGINT/SIGTERM or --duration)\n"
               "  play     republish a bag's messages on DDS, paced by log time\n"
               "  info     duration, topics, types, counts, rates, compression of an MCAP file\n"
               "  cat      messages decoded with their schemas, as text or JSON lines\n"
               "  recover  rebuild a valid, indexed bag from a truncated or damaged one\n"
               "  filter   copy a bag keeping only some topics (and the metadata)\n"
               "  prune    keep a folder of bags under a size cap, oldest files removed first\n");
}

int bag_record(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("topics", po::value<std::vector<std::string>>()->multitoken(), "topics to record")(
      "all,a", po::bool_switch(), "every topic discovered (the default without TOPIC)")(
      "exclude,x", po::value<std::string>()->default_value(""), "ECMAScript regex of topics not to record")(
      "output,o", po::value<std::string>()->required(), "bag file to write (.mcap)")(
      "compression", po::value<std::string>()->default_value("zstd"), "zstd, lz4 or none")(
      "duration", po::value<double>()->default_value(0.0), "stop after S seconds (0: at SIGINT/SIGTERM)")(
      "clock", po::value<std::string>()->default_value("utc"),
      "log_time: utc (receive time) or mission (each message's mission stamp, for a simulation)")(
      "stats", po::value<std::string>(), "write the recorder's counters to this JSON file");
  po::positional_options_description pos;
  pos.add("topics", -1);
  auto p = parse_options(argc, argv, "sbnav bag record [--all | TOPIC...] [--exclude REGEX] -o FILE.mcap", desc, pos,
                         "Records every topic it discovers (or the TOPICs) as raw CDR with each type's IDL as\n"
                         "schema, receive time (or with --clock mission the mission stamp) as log_time and\n"
                         "source timestamp as publish_time. Prints\n"
                         "per-topic counts and losses (from the writers' sequence numbers) at the end.\n"
                         "Exit status: 0 ok, 1 a storage failure or lost messages, 2 bad usage.");
  if (p.exit_status) return *p.exit_status;
  const double duration = p.vm["duration"].as<double>();
  if (duration < 0.0) {
    std::cerr << "sbnav bag record: --duration must be >= 0\n";
    return 2;
  }
  recorder::dds::RecorderOptions o;
  if (p.vm.count("topics")) o.topics = p.vm["topics"].as<std::vector<std::string>>();
  if (p.vm["all"].as<bool>() && !o.topics.empty()) {
    std::cerr << "sbnav bag record: --all and TOPIC... exclude each other\n";
    return 2;
  }
  o.exclude = p.vm["exclude"].as<std::string>();
  recorder::mcap::WriterOptions wo;
  try {
    std::regex check(o.exclude, std::regex::ECMAScript);
    wo.compression = recorder::mcap::parse_compression(p.vm["compression"].as<std::string>());
    o.clock = recorder::dds::parse_bag_clock(p.vm["clock"].as<std::string>());
  } catch (const std::exception& e) {
    std::cerr << "sbnav bag record: " << e.what() << "\n";
    return 2;
  }
  install_stop_handlers();
  auto writer = recorder::mcap::open_mcap_writer(p.vm["output"].as<std::string>(), wo);
  writer->add_metadata("sbnav", {{"version", sbnav::version::full()}, {"commit", sbnav::version::commit()},
                                 {"recorded_by", "sbnav bag record"}, {"clock", recorder::dds::to_string(o.clock)}});
  recorder::dds::Recorder rec(o, *writer);
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_bag_stop && rec.failure().empty() &&
         (duration <= 0.0 ||
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < duration))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  rec.stop();
  writer->close();
  const auto s = rec.stats();
  if (p.vm.count("stats")) std::ofstream(p.vm["stats"].as<std::string>()) << s.to_json().dump(2) << "\n";
  std::printf("%-48s %-32s %10s %6s\n", "topic", "type", "messages", "lost");
  for (const auto& t : s.topics)
    std::printf("%-48s %-32s %10llu %6llu\n", t.topic.c_str(), t.type.c_str(),
                static_cast<unsigned long long>(t.received), static_cast<unsigned long long>(t.lost));
  for (const auto& [t, why] : s.refused) std::printf("not recorded: %s (%s)\n", t.c_str(), why.c_str());
  if (!s.storage_error.empty()) {
    std::fprintf(stderr, "sbnav bag record: recording stopped: %s\n", s.storage_error.c_str());
    return 1;
  }
  return s.lost == 0 ? 0 : 1;
}

int bag_play(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "bag file")(
      "rate,r", po::value<double>()->default_value(1.0), "multiple of the recorded speed")(
      "fast", po::bool_switch(), "as fast as the readers accept (ignores log time)")(
      "topics", po::value<std::vector<std::string>>()->multitoken(), "only these topics")(
      "exclude,x", po::value<std::string>()->default_value(""), "ECMAScript regex of topics not to play")(
      "start", po::value<double>()->default_value(0.0), "skip the first S seconds of the bag")(
      "loop", po::bool_switch(), "start again at the end, until SIGINT/SIGTERM")(
      "remap", po::value<std::vector<std::string>>()->composing(), "FROM:=TO topic remapping (repeatable)")(
      "wait-readers", po::value<int>()->default_value(0), "wait until every topic has N readers first")(
      "live", po::value<int>(), "serve the played topics to Foxglove on this port (a bridge in this process)")(
      "live-bind", po::value<std::string>()->default_value("0.0.0.0"), "address the live bridge listens on")(
      "live-wait-clients", po::value<int>()->default_value(0), "play once N clients subscribed to every topic");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(argc, argv, "sbnav bag play FILE [--rate R | --fast] [--topics T...] [--exclude REGEX] [--start S] [--loop] [--remap FROM:=TO]", desc, pos,
                         "Republishes the recorded bytes with their type names and QoS. Reliable topics\n"
                         "are lossless: a slow reader slows the player down. Exit status: 0 ok, 1 failure,\n"
                         "2 bad usage or a bag that cannot be read.");
  if (p.exit_status) return *p.exit_status;
  recorder::dds::PlayOptions o;
  o.rate = p.vm["rate"].as<double>();
  o.fast = p.vm["fast"].as<bool>();
  o.start_s = p.vm["start"].as<double>();
  o.loop = p.vm["loop"].as<bool>();
  o.exclude = p.vm["exclude"].as<std::string>();
  o.wait_for_readers = p.vm["wait-readers"].as<int>();
  if (p.vm.count("topics")) o.topics = p.vm["topics"].as<std::vector<std::string>>();
  try {
    if (p.vm.count("remap")) o.remap = recorder::dds::parse_remaps(p.vm["remap"].as<std::vector<std::string>>());
    std::regex check(o.exclude, std::regex::ECMAScript);
    if (!(o.rate > 0.0) || o.start_s < 0.0 || o.wait_for_readers < 0)
      throw std::invalid_argument("--rate must be > 0, --start and --wait-readers >= 0");
  } catch (const std::exception& e) {
    std::cerr << "sbnav bag play: " << e.what() << "\n";
    return 2;
  }
  std::unique_ptr<recorder::storage::Reader> reader;
  try {
    reader = recorder::mcap::open_mcap_reader(p.vm["file"].as<std::string>());
  } catch (const recorder::storage::BagError& e) {
    std::cerr << "sbnav bag play: " << e.what() << "\n";
    return 2;
  }
  install_stop_handlers();
  // --live: a bridge in this process, with the recorded mission's datum (the default without one).
  std::unique_ptr<runtime::dds::Component> bridge;
  if (p.vm.count("live")) {
    const int port = p.vm["live"].as<int>();
    if (port < 0 || port > 65535) {
      std::cerr << "sbnav bag play: --live takes a TCP port (0-65535)\n";
      return 2;
    }
    sim::Datum datum;
    const auto md = reader->metadata();
    if (md.count("sbnav") && md.at("sbnav").count("mission_yaml")) {
      try {
        const YAML::Node d = YAML::Load(md.at("sbnav").at("mission_yaml"))["datum"];
        if (d && d.IsMap()) {
          datum.lat_deg = d["lat_deg"] ? d["lat_deg"].as<double>() : datum.lat_deg;
          datum.lon_deg = d["lon_deg"] ? d["lon_deg"].as<double>() : datum.lon_deg;
          datum.alt_m = d["alt_m"] ? d["alt_m"].as<double>() : datum.alt_m;
        }
      } catch (const YAML::Exception&) {
        // the bag's mission is only read for its datum: without one, the default
      }
    }
    std::ostringstream params;
    params.precision(17);
    params << "port: " << port << "\nbind: " << nlohmann::json(p.vm["live-bind"].as<std::string>()).dump()
           << "\ndatum_lat_deg: " << datum.lat_deg << "\ndatum_lon_deg: " << datum.lon_deg
           << "\ndatum_alt_m: " << datum.alt_m << "\nwait_clients: " << std::max(0, p.vm["live-wait-clients"].as<int>())
           << "\n";
    try {
      bridge = bridge::make_bridge_component();
      auto bp = runtime::dds::Params::from_text(params.str(), "bag play --live");
      bridge->configure(bp);
      bridge->activate();
    } catch (const std::exception& e) {
      std::cerr << "sbnav bag play: --live " << port << ": " << e.what() << "\n";
      if (bridge) bridge->release();
      return 1;
    }
    // The bridge is a reader of every topic: the player waits for it, so that it misses nothing.
    o.wait_for_readers = std::max(o.wait_for_readers, 1);
    std::fprintf(stderr, "sbnav bag play: live on ws://%s:%d (Foxglove: open connection, Foxglove WebSocket)\n",
                 p.vm["live-bind"].as<std::string>().c_str(), port);
  }
  const auto s = recorder::dds::play(*reader, o, &g_bag_stop);
  if (bridge) bridge->release();  // its clients get what is queued first
  for (const auto& [t, n] : s.per_topic) std::printf("%-48s %10llu\n", t.c_str(), static_cast<unsigned long long>(n));
  std::printf("published %llu messages in %.2f s%s\n", static_cast<unsigned long long>(s.published), s.wall_s,
              s.loops ? (" (" + std::to_string(s.loops) + " loops)").c_str() : "");
  if (s.upgraded > 0)
    std::printf("%llu of them recorded with an older schema, republished with its appended members at 0\n",
                static_cast<unsigned long long>(s.upgraded));
  if (s.undecodable > 0) {
    std::fprintf(stderr, "sbnav bag play: %llu messages did not decode with their bag schema and were not published\n",
                 static_cast<unsigned long long>(s.undecodable));
    return 1;
  }
  return 0;
}

int bag_info(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "MCAP file")("json", po::bool_switch(), "JSON output");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(argc, argv, "sbnav bag info FILE [--json]", desc, pos,
                         "Works on any valid MCAP file; from its summary when it has one. A corrupt or\n"
                         "truncated file: an error with the byte offset, exit status 1.");
  if (p.exit_status) return *p.exit_status;
  try {
    const auto info = recorder::mcap::bag_info(p.vm["file"].as<std::string>());
    if (p.vm["json"].as<bool>())
      std::cout << recorder::mcap::to_json(info).dump(2) << "\n";
    else
      std::cout << recorder::mcap::format_bag_info(info);
  } catch (const recorder::storage::BagError& e) {
    std::cerr << "sbnav bag info: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int bag_cat(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("file", po::value<std::string>()->required(), "MCAP file")(
      "topic,t", po::value<std::vector<std::string>>()->composing(), "only this topic (repeatable)")(
      "json", po::bool_switch(), "one JSON object per line")(
      "limit,n", po::value<std::uint64_t>()->default_value(0), "stop after N messages (0: all)");
  po::positional_options_description pos;
  pos.add("file", 1);
  auto p = parse_options(argc, argv, "sbnav bag cat FILE [--topic T] [--json] [--limit N]", desc, pos,
                         "Decodes every message with its channel's omgidl schema (CDR). Messages whose schema\n"
                         "is missing or not omgidl are printed as their size and first bytes; a message that\n"
                         "does not decode is reported on stderr and counted. Exit status: 0 ok, 1 a damaged\n"
                         "file or undecodable messages, 2 bad usage.");
  if (p.exit_status) return *p.exit_status;
  std::set<std::string> topics;
  if (p.vm.count("topic"))
    for (const auto& t : p.vm["topic"].as<std::vector<std::string>>()) topics.insert(t);
  const bool json = p.vm["json"].as<bool>();
  const std::uint64_t limit = p.vm["limit"].as<std::uint64_t>();
  std::uint64_t printed = 0, undecoded = 0;
  try {
    auto reader = recorder::mcap::open_mcap_reader(p.vm["file"].as<std::string>());
    struct Route {
      std::string topic, type;
      std::unique_ptr<recorder::schema::MessageDecoder> decoder;
      std::string why_not;
    };
    std::map<recorder::storage::ChannelId, Route> routes;
    std::set<std::string> present;
    for (const auto& c : reader->channels()) {
      present.insert(c.channel.topic);
      if (!topics.empty() && !topics.count(c.channel.topic)) continue;
      Route r{c.channel.topic, c.channel.schema.name, nullptr, ""};
      if (c.channel.schema.encoding != "omgidl") {
        r.why_not = c.channel.schema.encoding.empty() ? "no schema" : "schema encoding " + c.channel.schema.encoding;
      } else if (c.channel.message_encoding != "cdr") {
        r.why_not = "message encoding " + c.channel.message_encoding;
      } else {
        try {
          r.decoder = std::make_unique<recorder::schema::MessageDecoder>(c.channel.schema.data, c.channel.schema.name);
        } catch (const std::exception& e) {
          r.why_not = std::string("schema: ") + e.what();
        }
      }
      routes.emplace(c.id, std::move(r));
    }
    for (const auto& t : topics)
      if (!present.count(t)) std::cerr << "sbnav bag cat: warning: no topic " << t << " in the bag\n";
    // A bag on the mission clock: log times are mission seconds, not dates of 1970.
    const auto md = reader->metadata();
    const bool mission_clock =
        md.count("sbnav") && md.at("sbnav").count("clock") && md.at("sbnav").at("clock") == "mission";
    reader->read([&](const recorder::storage::MessageView& m) {
      auto it = routes.find(m.channel);
      if (it == routes.end()) return true;
      const Route& r = it->second;
      nlohmann::ordered_json line;
      line["topic"] = r.topic;
      line["log_time_ns"] = m.log_time_ns;
      line["publish_time_ns"] = m.publish_time_ns;
      line["sequence"] = m.sequence;
      if (r.decoder) {
        try {
          line["message"] = r.decoder->decode_ordered(m.data, m.size);
        } catch (const std::exception& e) {
          ++undecoded;
          std::cerr << "sbnav bag cat: " << r.topic << " message " << m.sequence << ": " << e.what() << "\n";
          line["undecoded"] = e.what();
        }
      } else {
        static const char* hex = "0123456789abcdef";
        std::string head;
        for (std::size_t i = 0; i < std::min<std::size_t>(m.size, 32); ++i) {
          head += hex[m.data[i] >> 4];
          head += hex[m.data[i] & 15];
        }
        line["size"] = m.size;
        line["head_hex"] = head;
        line["not_decoded"] = r.why_not;
      }
      if (json) {
        std::cout << line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
      } else {
        if (mission_clock) {
          char t[48];
          std::snprintf(t, sizeof t, "%llu.%09llu", static_cast<unsigned long long>(m.log_time_ns / 1'000'000'000u),
                        static_cast<unsigned long long>(m.log_time_ns % 1'000'000'000u));
          std::cout << "mission " << t << " s";
        } else {
          std::cout << recorder::mcap::iso_utc(m.log_time_ns);
        }
        std::cout << " " << r.topic << " ";
        if (line.contains("message"))
          std::cout << line["message"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        else
          std::cout << "<" << m.size << " bytes, " << (r.why_not.empty() ? "undecodable" : r.why_not) << ">";
        std::cout << "\n";
      }
      return limit == 0 || ++printed < limit;
    });
  } catch (const recorder::storage::BagError& e) {
    std::cout.flush();
    std::cerr << "sbnav bag cat: " << e.what() << "\n";
    return 1;
  }
  if (undecoded) {
    std::cerr << "sbnav bag cat: " << undecoded << " messages did not decode\n";
    return 1;
  }
  return 0;
}

/// `bag recover --cut-in DIR`: every bag under DIR that was not closed (a recorder killed,
/// a power cut) and has not been written to for `min_age_s` is recovered in place: the
/// original is kept as <stem>.cut.mcap, as `sbnav run` does, and the valid bag takes its
/// name. A closed bag is told by its summary (bag_info), without reading it through.
int recover_cut_bags(const std::string& dir, double min_age_s, const std::string& folder, bool json) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    std::cerr << "sbnav bag recover: " << dir << " is not a folder\n";
    return 2;
  }
  std::vector<fs::path> bags;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path& f = it->path();
    const std::string name = f.filename().string();
    const bool is_cut = name.size() > 9 && name.compare(name.size() - 9, 9, ".cut.mcap") == 0;
    if (!it->is_regular_file(ec) || f.extension() != ".mcap" || is_cut) continue;
    if (!folder.empty() && f.parent_path().filename() != folder) continue;
    bags.push_back(f);
  }
  std::sort(bags.begin(), bags.end());
  const auto now = fs::file_time_type::clock::now();
  int status = 0, recovered = 0;
  nlohmann::json report = nlohmann::json::array();
  for (const auto& f : bags) {
    const auto mtime = fs::last_write_time(f, ec);
    if (ec || now - mtime < std::chrono::duration_cast<fs::file_time_type::duration>(std::chrono::duration<double>(min_age_s)))
      continue;  // being written (another host's recorder), or gone
    try {
      recorder::mcap::bag_info(f.string());
      continue;  // closed: nothing to do
    } catch (const std::exception&) {
    }
    const fs::path cut = f.parent_path() / (f.stem().string() + ".cut.mcap");
    nlohmann::json entry = {{"path", f.string()}, {"cut", cut.string()}};
    try {
      fs::rename(f, cut);
      const auto r = recorder::mcap::recover(cut.string(), f.string());
      entry["recover"] = recorder::mcap::to_json(r);
      if (!json)
        std::printf("recovered %s (%llu messages kept; the cut original is %s)\n", f.string().c_str(),
                    static_cast<unsigned long long>(r.messages_kept), cut.filename().string().c_str());
      ++recovered;
    } catch (const std::exception& e) {
      entry["error"] = e.what();
      std::cerr << "sbnav bag recover: " << f.string() << ": " << e.what() << "\n";
      status = 1;
    }
    report.push_back(entry);
  }
  if (json) std::cout << nlohmann::json{{"recovered", report}}.dump(2) << "\n";
  else std::printf("%s: %zu bag(s), %d recovered\n", dir.c_str(), bags.size(), recovered);
  return status;
}

int bag_recover(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("input", po::value<std::string>(), "damaged bag")(
      "output,o", po::value<std::string>(), "repaired bag to write")("json", po::bool_switch(), "JSON report")(
      "cut-in", po::value<std::string>(), "recover in place every bag under this folder that was not closed")(
      "min-age-s", po::value<double>()->default_value(60.0), "--cut-in: leave bags written to this recently")(
      "folder", po::value<std::string>()->default_value(""),
      "--cut-in: only bags in folders of this name (a host's: auv, asv)");
  po::positional_options_description pos;
  pos.add("input", 1);
  auto p = parse_options(argc, argv, "sbnav bag recover IN -o OUT | sbnav bag recover --cut-in DIR", desc, pos,
                         "Keeps every complete, intact chunk and record of IN (cut short by kill -9 or a\n"
                         "power loss, or with a damaged tail) and writes them as a valid, indexed bag.\n"
                         "--cut-in DIR does it in place for every bag under DIR that was not closed and\n"
                         "has not been written to for --min-age-s (and, with --folder, is in a folder of\n"
                         "that name): the original becomes <stem>.cut.mcap. sbnav@<host>.service runs it\n"
                         "before each start, on <host>'s bags, after a crash or a power cut.\n"
                         "Exit status: 0 repaired (or nothing to repair), 1 not an MCAP file or I/O error,\n"
                         "2 bad usage.");
  if (p.exit_status) return *p.exit_status;
  const bool json = p.vm["json"].as<bool>();
  if (p.vm.count("cut-in")) {
    if (p.vm.count("input") || p.vm.count("output")) {
      std::cerr << "sbnav bag recover: --cut-in takes no IN or OUT\n";
      return 2;
    }
    const double age = p.vm["min-age-s"].as<double>();
    if (!std::isfinite(age) || age < 0.0) {
      std::cerr << "sbnav bag recover: --min-age-s must be >= 0\n";
      return 2;
    }
    return recover_cut_bags(p.vm["cut-in"].as<std::string>(), age, p.vm["folder"].as<std::string>(), json);
  }
  if (!p.vm.count("input") || !p.vm.count("output")) {
    std::cerr << "sbnav bag recover: give IN and -o OUT, or --cut-in DIR\nusage: sbnav bag recover IN -o OUT\n";
    return 2;
  }
  if (p.vm["input"].as<std::string>() == p.vm["output"].as<std::string>()) {
    std::cerr << "sbnav bag recover: OUT must differ from IN\n";
    return 2;
  }
  try {
    const auto r = recorder::mcap::recover(p.vm["input"].as<std::string>(), p.vm["output"].as<std::string>());
    if (json)
      std::cout << recorder::mcap::to_json(r).dump(2) << "\n";
    else
      std::cout << recorder::mcap::format_recover_report(r);
  } catch (const recorder::storage::BagError& e) {
    std::cerr << "sbnav bag recover: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int bag_filter(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("input", po::value<std::string>()->required(), "bag to read")(
      "output,o", po::value<std::string>()->required(), "bag to write")(
      "topics", po::value<std::vector<std::string>>()->multitoken(), "keep only these topics")(
      "exclude,x", po::value<std::string>()->default_value(""), "ECMAScript regex of topics to drop")(
      "compression", po::value<std::string>()->default_value("zstd"), "zstd, lz4 or none");
  po::positional_options_description pos;
  pos.add("input", 1);
  auto p = parse_options(argc, argv, "sbnav bag filter IN -o OUT [--topics T...] [--exclude REGEX]", desc, pos,
                         "Copies the selected channels with their schemas, metadata, message times and\n"
                         "sequence numbers into a new bag. Exit status: 0 ok, 1 unreadable input or write\n"
                         "failure, 2 bad usage.");
  if (p.exit_status) return *p.exit_status;
  std::set<std::string> keep;
  if (p.vm.count("topics"))
    for (const auto& t : p.vm["topics"].as<std::vector<std::string>>()) keep.insert(t);
  std::optional<std::regex> exclude;
  recorder::mcap::WriterOptions wo;
  try {
    if (!p.vm["exclude"].as<std::string>().empty()) exclude = std::regex(p.vm["exclude"].as<std::string>());
    wo.compression = recorder::mcap::parse_compression(p.vm["compression"].as<std::string>());
  } catch (const std::exception& e) {
    std::cerr << "sbnav bag filter: " << e.what() << "\n";
    return 2;
  }
  if (p.vm["input"].as<std::string>() == p.vm["output"].as<std::string>()) {
    std::cerr << "sbnav bag filter: OUT must differ from IN\n";
    return 2;
  }
  try {
    auto reader = recorder::mcap::open_mcap_reader(p.vm["input"].as<std::string>());
    auto writer = recorder::mcap::open_mcap_writer(p.vm["output"].as<std::string>(), wo);
    for (const auto& [name, values] : reader->metadata()) writer->add_metadata(name, values);
    std::map<recorder::storage::ChannelId, recorder::storage::ChannelId> ids;
    for (const auto& c : reader->channels()) {
      if (!keep.empty() && !keep.count(c.channel.topic)) continue;
      if (exclude && std::regex_search(c.channel.topic, *exclude)) continue;
      ids[c.id] = writer->add_channel(c.channel);
    }
    std::uint64_t kept = 0;
    reader->read([&](const recorder::storage::MessageView& m) {
      auto it = ids.find(m.channel);
      if (it == ids.end()) return true;
      recorder::storage::MessageView out = m;
      out.channel = it->second;
      writer->write(out);
      ++kept;
      return true;
    });
    writer->close();
    std::printf("kept %zu channels, %llu messages\n", ids.size(), static_cast<unsigned long long>(kept));
  } catch (const recorder::storage::BagError& e) {
    std::cerr << "sbnav bag filter: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int cmd_bag(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string sub = argv[1];
  if (sub == "--help" || sub == "-h") {
    usage(stdout);
    return 0;
  }
  static const std::map<std::string, int (*)(int, char**)> table = {
      {"record", bag_record}, {"play", bag_play}, {"info", bag_info}, {"cat", bag_cat}, {"recover", bag_recover},
      {"filter", bag_filter}, {"prune", bag_prune}};
  const auto it = table.find(sub);
  if (it == table.end()) {
    std::fprintf(stderr, "sbnav bag: unknown command '%s'\n\n", sub.c_str());
    usage(stderr);
    return 2;
  }
  return it->second(argc - 1, argv + 1);
}

}  // namespace sbnav::cli
