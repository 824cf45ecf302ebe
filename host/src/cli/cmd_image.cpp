// strapcal image encode|decode — the binary parameter image.
#include <cstdio>
#include <iostream>

#include "cli/command.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "sc/image.h"

namespace {

void encode(const std::string &in, const std::string &out) {
  const sc::ParamsFile f = sc::load_params_file(in);
  sc_cal_t cal;
  sc::check(sc_cal_from_params(&f.params, &cal), in + ": cannot quantise to the image formats");
  std::uint8_t buf[SC_IMAGE_SIZE];
  std::size_t len = 0;
  sc::check(sc_image_encode(&cal, buf, sizeof buf, &len), "image encode", sc::ErrorCode::Internal);
  sc::write_file_atomic(out, buf, len);
  std::printf("wrote %s (%zu bytes, format %u, serial \"%s\", calibration id %u)\n", out.c_str(),
              len, SC_IMAGE_VERSION, sc::serial_string(f.params).c_str(), cal.cal_id);
}

void decode(const std::string &in, const std::string &out) {
  const auto bytes = sc::read_file_bytes(in);
  sc_cal_t cal;
  const sc_status_t st = sc_image_decode(bytes.data(), bytes.size(), &cal);
  if (st != SC_OK) throw sc::Error(in + ": invalid parameter image: " + sc_status_str(st));
  // Both versions decode; the JSON and a note on stderr say which one this was (stdout stays the
  // parameter set alone).
  const unsigned version = sc_image_version(bytes.data(), bytes.size());
  std::fprintf(stderr, "%s: image format version %u (%zu bytes)%s\n", in.c_str(), version,
               bytes.size(),
               version == 1u ? ": no K2, G2 or overload terms (decoded as 0, detection off)" : "");
  sc_params_t p;
  sc_cal_to_params(&cal, &p);
  nlohmann::json j = sc::params_to_json(p);
  j["image_format_version"] = version;
  const std::string text = j.dump(2) + "\n";
  if (out.empty())
    std::cout << text;
  else
    sc::write_file_atomic(out, text);
}

const sc::cli::Registrar reg{
    "image", [](CLI::App &app) {
      auto *cmd =
          app.add_subcommand("image", "Encode a parameter set to the binary image, or decode one");
      cmd->require_subcommand(1);
      auto *enc = cmd->add_subcommand(
          "encode", "PARAMS.json -> binary image (quantised to the firmware formats)");
      static std::string enc_in, enc_out, dec_in, dec_out;
      enc->add_option("params", enc_in, "parameter set (JSON)")
          ->required()
          ->check(CLI::ExistingFile);
      enc->add_option("-o,--out", enc_out, "image file to write")->required();
      enc->callback([] { encode(enc_in, enc_out); });
      auto *dec = cmd->add_subcommand(
          "decode",
          "binary image (format version 1 or 2) -> parameter set (JSON); non-zero exit on a bad "
          "image");
      dec->add_option("image", dec_in, "image file")->required()->check(CLI::ExistingFile);
      dec->add_option("-o,--out", dec_out, "write the JSON here instead of stdout");
      dec->callback([] { decode(dec_in, dec_out); });
    }};

}  // namespace
