#include "annloc/io/learned_io.h"

#include <cmath>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "annloc/common/error.h"
#include "annloc/io/fann_net_io.h"
#include "annloc/io/report.h"

namespace annloc::io {
namespace {

constexpr int kFormatVersion = 1;

}  // namespace

nlohmann::json CodecJson(const ScanNetCodec& c) {
  nlohmann::json j = {{"min", {c.positions.min.x(), c.positions.min.y()}},
                      {"max", {c.positions.max.x(), c.positions.max.y()}},
                      {"max_range", c.max_range},
                      {"beams", c.beams},
                      {"scan_scale", c.scan_scale == ScanScale::kSymmetric ? "symmetric" : "unit"},
                      {"features", std::string(ScanFeaturesName(c.features))},
                      {"fourier_terms", c.fourier_terms},
                      {"angle_min", c.angle_min},
                      {"angle_increment", c.angle_increment}};
  if (!c.input_mean.empty()) {
    j["input_mean"] = c.input_mean;
    j["input_inv_std"] = c.input_inv_std;
  }
  return j;
}

// The input part of a codec from CodecJson's object (the box is read, and
// checked, only with 'with_box').
ScanNetCodec CodecFromJson(const nlohmann::json& r, const TargetSpec& spec,
                           const std::string& where, bool with_box) {
  ScanNetCodec c;
  c.targets = spec;
  if (with_box) {
    c.positions.min = {r.at("min").at(0).get<double>(), r.at("min").at(1).get<double>()};
    c.positions.max = {r.at("max").at(0).get<double>(), r.at("max").at(1).get<double>()};
    Require((c.positions.max - c.positions.min).minCoeff() > 0, where + "bad box");
  }
  c.max_range = r.at("max_range").get<double>();
  c.beams = r.at("beams").get<int>();
  const std::string scale = r.at("scan_scale").get<std::string>();
  Require(scale == "symmetric" || scale == "unit", where + "bad scan_scale '" + scale + "'");
  c.scan_scale = scale == "symmetric" ? ScanScale::kSymmetric : ScanScale::kUnit;
  Require(c.max_range > 0 && c.beams >= 1, where + "bad range or beams");
  // Files written before the beam geometry was stored: a 360-degree laser.
  c.angle_min = r.value("angle_min", -kPi);
  c.angle_increment = r.value("angle_increment", 2 * kPi / c.beams);
  Require(std::isfinite(c.angle_min) && std::isfinite(c.angle_increment) && c.angle_increment > 0,
          where + "bad angle_min or angle_increment");
  c.SetFeatures(ScanFeaturesFromName(r.value("features", std::string("ranges")), where),
                r.value("fourier_terms", 32));
  if (r.contains("input_mean")) {
    c.input_mean = r.at("input_mean").get<std::vector<float>>();
    c.input_inv_std = r.at("input_inv_std").get<std::vector<float>>();
    Require(static_cast<int>(c.input_mean.size()) == c.num_inputs() &&
                c.input_inv_std.size() == c.input_mean.size(),
            where + "standardisation has the wrong size");
  }
  return c;
}

void WriteResponsibleNets(const std::filesystem::path& dir, const ResponsibleNets& nets) {
  Require(nets.regions() > 0, "responsible nets: nothing to save (not trained)");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  Require(!ec, "cannot create '" + dir.string() + "': " + ec.message());
  nlohmann::json j;
  j["format"] = "annloc-responsible-nets";
  j["version"] = kFormatVersion;
  j["heading"] = std::string(HeadingEncodingName(nets.options().heading));
  j["tie_margin"] = nets.options().tie_margin;
  j["max_alternatives"] = nets.options().max_alternatives;
  j["min_alternative_probability"] = nets.options().min_alternative_probability;
  j["consistency_stddev_m"] = nets.options().consistency_stddev_m;
  j["overlap_m"] = nets.options().split.overlap_m;
  j["method"] = nets.options().split.method;
  nlohmann::json regions_json = nlohmann::json::array();
  for (int k = 0; k < nets.regions(); ++k) {
    nlohmann::json r = CodecJson(nets.region_codec(k));
    r["center"] = {nets.split().centers[k].x(), nets.split().centers[k].y()};
    r["network"] = "region_" + std::to_string(k) + ".net";
    regions_json.push_back(r);
    WriteFannNet(dir / ("region_" + std::to_string(k) + ".net"), nets.region_network(k));
  }
  j["regions"] = regions_json;
  if (nets.regions() > 1) {
    j["classifier"] = "classifier.net";
    j["classifier_codec"] = CodecJson(nets.classifier_codec());
    WriteFannNet(dir / "classifier.net", nets.classifier());
  }
  WriteJsonFile(dir / "responsible.json", j);
}

ResponsibleNets ReadResponsibleNets(const std::filesystem::path& dir) {
  const std::filesystem::path meta = dir / "responsible.json";
  const std::string where = meta.string() + ": ";
  const nlohmann::json j = ReadJsonFile(meta);
  ResponsibleNets::Parts p;
  try {
    Require(j.value("format", "") == "annloc-responsible-nets",
            where + "not an annloc responsible-nets file");
    Require(j.at("version").get<int>() == kFormatVersion,
            where + "unsupported version " + j.at("version").dump());
    p.options.heading = HeadingEncodingFromName(j.at("heading").get<std::string>(), where);
    p.options.tie_margin = j.at("tie_margin").get<double>();
    p.options.max_alternatives = j.value("max_alternatives", 0);
    p.options.min_alternative_probability = j.value("min_alternative_probability", 0.02);
    p.options.consistency_stddev_m = j.at("consistency_stddev_m").get<double>();
    p.options.split.overlap_m = j.at("overlap_m").get<double>();
    p.options.split.method = j.at("method").get<std::string>();
    const nlohmann::json& rs = j.at("regions");
    Require(rs.is_array() && !rs.empty() && rs.size() <= static_cast<size_t>(kMaxRegions),
            where + "'regions' must be a list of 1..256 regions");
    p.options.split.regions = static_cast<int>(rs.size());
    TargetSpec spec;
    spec.x = spec.y = true;
    spec.heading = p.options.heading;
    for (size_t k = 0; k < rs.size(); ++k) {
      const nlohmann::json& r = rs[k];
      ScanNetCodec c =
          CodecFromJson(r, spec, where + "region " + std::to_string(k) + ": ", /*with_box=*/true);
      if (k > 0) {
        const ScanNetCodec& c0 = p.region_codecs[0];
        Require(c.beams == c0.beams, where + "regions disagree on the number of beams");
        Require(c.features == c0.features && c.fourier_terms == c0.fourier_terms &&
                    c.max_range == c0.max_range && c.scan_scale == c0.scan_scale &&
                    c.input_mean == c0.input_mean && c.input_inv_std == c0.input_inv_std,
                where + "region " + std::to_string(k) +
                    ": its input encoding differs from region 0's (all regions read the same)");
      }
      p.split.centers.emplace_back(r.at("center").at(0).get<double>(),
                                   r.at("center").at(1).get<double>());
      nn::Network net = ReadFannNet(dir / r.at("network").get<std::string>());
      c.CheckNetwork(net, (dir / r.at("network").get<std::string>()).string());
      p.region_nets.push_back(std::move(net));
      p.options.features = c.features;
      p.options.fourier_terms = c.fourier_terms;
      p.options.standardize = !c.input_mean.empty();
      p.region_codecs.push_back(c);
    }
    p.classifier_codec = p.region_codecs[0];
    if (rs.size() > 1) {
      if (j.contains("classifier_codec")) {
        p.classifier_codec =
            CodecFromJson(j.at("classifier_codec"), spec, where + "classifier_codec: ",
                          /*with_box=*/false);
        Require(p.classifier_codec.beams == p.region_codecs[0].beams,
                where + "classifier_codec: beams disagree with the regions'");
        p.options.classifier_features = p.classifier_codec.features;
        p.options.classifier_fourier_terms = p.classifier_codec.fourier_terms;
      }
      const std::filesystem::path cp = dir / j.at("classifier").get<std::string>();
      p.classifier = ReadFannNet(cp);
      const int want_in = p.classifier_codec.num_inputs();
      Require(p.classifier.num_inputs() == want_in &&
                  p.classifier.num_outputs() == static_cast<int>(rs.size()),
              cp.string() + ": classifier has " + std::to_string(p.classifier.num_inputs()) +
                  " inputs and " + std::to_string(p.classifier.num_outputs()) +
                  " outputs, expected " + std::to_string(want_in) + " and " +
                  std::to_string(rs.size()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + e.what());
  }
  return ResponsibleNets::FromParts(std::move(p));
}

RoomClassifier ReadRoomClassifier(const std::filesystem::path& path,
                                  std::vector<std::string> room_names, const LaserOptions& laser,
                                  RoomClassifierOptions options) {
  nn::Network net = ReadFannNet(path);
  if (options.output == RoomOutput::kSoftmax) {
    net.SetActivation(net.num_layers() - 1, nn::Activation::kSoftmax);
  }
  return RoomClassifier(std::move(net), std::move(room_names), laser, options);
}

void WriteRoomClassifier(const std::filesystem::path& path, const RoomClassifier& classifier) {
  nn::Network copy = classifier.network();
  if (classifier.options().output == RoomOutput::kSoftmax) {
    copy.SetActivation(copy.num_layers() - 1, nn::Activation::kLinear);
  }
  WriteFannNet(path, copy);
}

}  // namespace annloc::io
