#pragma once
// Helpers of the EvoLogics tests: owned copies of decoder events and fixture reading.

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/drivers/evologics/decoder.hpp"

namespace sbnav::drivers::evologics::test {

/// An event with its views copied, so that it outlives the decoder's buffer.
struct Owned {
  Event ev;
  std::string command, name, text, data;
};

inline Owned own(const Event& ev) {
  Owned o{ev, std::string(ev.command), std::string(ev.name), std::string(ev.text),
          std::string(ev.im.data)};
  o.ev.command = o.ev.name = o.ev.text = o.ev.im.data = {};
  return o;
}

/// Feeds `bytes` in chunks of `chunk` bytes and returns every event.
inline std::vector<Owned> decode(Decoder& d, std::string_view bytes, std::size_t chunk) {
  std::vector<Owned> out;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) {
    d.feed(bytes.substr(i, chunk), [&](const Event& ev) { out.push_back(own(ev)); });
  }
  return out;
}

inline std::vector<Owned> decode(std::string_view bytes, DecoderConfig cfg = {},
                                 std::size_t chunk = 1 << 20) {
  Decoder d(cfg);
  return decode(d, bytes, chunk);
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ADD_FAILURE() << "cannot read " << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// `+++AT:<len>:<text>\r\n`, written out by hand (not with the encoder under test).
inline std::string notification_frame(std::string_view text) {
  return "+++AT:" + std::to_string(text.size()) + ":" + std::string(text) + "\r\n";
}

inline DecoderConfig command_mode() {
  DecoderConfig c;
  c.data_mode = false;
  return c;
}

}  // namespace sbnav::drivers::evologics::test
