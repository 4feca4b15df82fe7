// SPDX-License-Identifier: Apache-2.0
// tachyctl snapshot: one telescope camera image (instrument.capture) saved
// as a PNG file, with where the telescope pointed and the camera's
// intrinsics, so a pixel picked in it can be given to `corner --pixel`.
#include <fmt/core.h>

#include <fstream>

#include "session.hpp"
#include "tachy/protocol/base64.hpp"

namespace tachyctl {

std::vector<GroupCommand> add_snapshot_command(CLI::App& cli) {
  auto out_path = std::make_shared<std::string>("snapshot.png");
  auto* snapshot = cli.add_subcommand("snapshot", "one camera image at the current pointing, saved as PNG");
  snapshot->add_option("--out", *out_path, "PNG file to write")->capture_default_str();
  return {{snapshot, [out_path](Session& session, Global& g) {
             nlohmann::json image = session.call("instrument.capture");
             auto decoded = tachy::protocol::base64_decode(image.value("data_base64", std::string{}));
             if (auto* error = std::get_if<tachy::protocol::Base64Error>(&decoded)) {
               throw Exit{kExitRpcError, "instrument.capture: the image is not valid base64: " + error->message};
             }
             const auto& png = std::get<std::string>(decoded);
             std::ofstream file(*out_path, std::ios::binary);
             file.write(png.data(), static_cast<std::streamsize>(png.size()));
             file.close();
             if (!file) throw Exit{kExitUsage, "cannot write " + *out_path};
             image.erase("data_base64");
             image["file"] = *out_path;
             image["bytes"] = png.size();
             print_as(g, image, [&g](const nlohmann::json& r) {
               const auto& k = r["intrinsics"];
               fmt::print(*g.out, "{}: {} x {} px, {} bytes\n", r.value("file", std::string{}), r.value("width_px", 0),
                          r.value("height_px", 0), r.value("bytes", 0ULL));
               fmt::print(*g.out, "taken at hz {}  v {}\n", angle_text(r["pointing"]["hz"], g.unit),
                          angle_text(r["pointing"]["v"], g.unit));
               fmt::print(*g.out, "camera: fx {:.1f} fy {:.1f} px, principal point ({:.1f}, {:.1f}) px\n",
                          k.value("fx_px", 0.0), k.value("fy_px", 0.0), k.value("cx_px", 0.0), k.value("cy_px", 0.0));
             });
             return kExitOk;
           }}};
}

}  // namespace tachyctl
