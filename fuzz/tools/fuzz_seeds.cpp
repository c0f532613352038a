// Writes the seeds fuzz/seed_corpus.py cannot write from files of the tree, in the targets' input
// layouts. Usage: osprey_fuzz_seeds dds|camera_folder OUTDIR.
//   dds: for every codec type, the sample a default C++ message serializes to (XCDR1 little-endian
//        and XCDR2 big-endian): TYPE, 4-byte encapsulation header, payload (targets/dds_sample.cpp).
//   camera_folder: small images in every format the folder camera reads, mono and colour, 8 and 16
//        bits, followed by a timestamps.csv (targets/camera_folder.cpp).
//   mavlink: every message of the codec as a v2, a signed v2 and (ids below 256) a v1 frame, and
//        streams of them all read in small pieces, behind the mode byte (targets/mavlink.cpp).
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "../../tests/support/mavlink_samples.hpp"
#include "osprey/dds/codec.hpp"
#include "osprey/mavlink/encoder.hpp"

namespace {

void write_seed(const std::filesystem::path& file, std::size_t type, const osprey::dds::MessageCodec& codec,
                const void* message, bool big_endian) {
  const std::uint32_t version = big_endian ? 2 : 1;
  std::string bytes{static_cast<char>(type), 0, static_cast<char>(big_endian ? 6 : 1), 0, 0};
  codec.with_sample(message, [&](const void* sample) {
    dds_ostream_t os;
    dds_ostream_init(&os, 0, version);
    if (big_endian) {
      dds_stream_writeBE(reinterpret_cast<dds_ostreamBE_t*>(&os), static_cast<const char*>(sample),
                         codec.descriptor().m_ops);
    } else {
      dds_stream_writeLE(reinterpret_cast<dds_ostreamLE_t*>(&os), static_cast<const char*>(sample),
                         codec.descriptor().m_ops);
    }
    bytes.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
    dds_ostream_fini(&os);
  });
  std::ofstream(file, std::ios::binary) << bytes;
}

void dds_seeds(const std::filesystem::path& out) {
  const std::vector<std::string> types = osprey::dds::codec_type_names();
  for (std::size_t i = 0; i < types.size(); ++i) {
    const osprey::dds::MessageCodec& codec = *osprey::dds::find_codec(types[i]);
    std::vector<char> zero(codec.descriptor().m_size, 0);
    std::shared_ptr<const void> message;
    try {
      message = codec.from_sample(zero.data());
    } catch (const std::exception& e) {  // a zero enum value that the type does not have
      std::fprintf(stderr, "%s: no seed (%s)\n", types[i].c_str(), e.what());
      continue;
    }
    const std::string name = types[i].substr(types[i].rfind('.') + 1);
    write_seed(out / (name + "_xcdr1_le"), i, codec, message.get(), false);
    write_seed(out / (name + "_xcdr2_be"), i, codec, message.get(), true);
  }
}

void camera_folder_seeds(const std::filesystem::path& out) {
  const std::string stamps = "\n#%%\nfile,stamp_s\nframe.png,0.0\nframe2.png,0.05\n";
  for (const int type : {CV_8UC1, CV_8UC3, CV_16UC1}) {
    cv::Mat image(48, 64, type);
    cv::randu(image, 0, type == CV_16UC1 ? 65535 : 255);
    for (const char* ext : {".png", ".jpg", ".bmp", ".tif", ".pgm", ".ppm"}) {
      std::vector<unsigned char> bytes;
      try {
        if (!cv::imencode(ext, image, bytes)) continue;
      } catch (const cv::Exception&) {  // a depth or channel count the format does not store
        continue;
      }
      const std::string name = "64x48_" + std::to_string(type) + ext;
      std::ofstream(out / name, std::ios::binary) << std::string(bytes.begin(), bytes.end()) << stamps;
    }
  }
}

}  // namespace

void mavlink_seeds(const std::filesystem::path& out) {
  namespace mav = osprey::mavlink;
  const auto key = mav::SigningKey::from_passphrase("osprey fuzz");  // the target's key
  std::string all, all_signed;
  const auto write = [&](const std::string& name, char mode, const std::string& bytes) {
    std::ofstream(out / name, std::ios::binary) << mode << bytes;
  };
  std::uint64_t timestamp = 1000;
  mav::for_each_message_type([&]<class M>() {
    const M m = osprey::test::mavlink_sample<M>(1);
    std::array<std::uint8_t, mav::kMaxFrameLength> f{};
    mav::Encoder encoder(1, 1);
    std::string v2(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(encoder.encode(m, f)));
    encoder.enable_signing(key, 1);
    std::string signed_v2(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(encoder.encode_at(m, f, ++timestamp)));
    const std::string name(M::kInfo.name);
    write(name + "_v2", 0, v2);
    write(name + "_signed", 1, signed_v2);
    if constexpr (M::kInfo.id < 256) {
      const auto payload = osprey::test::mavlink_payload(m);
      const std::size_t n = mav::encode_frame_v1(M::kInfo, {0, 1, 1}, payload.data(), f);
      write(name + "_v1", 0, std::string(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(n)));
    }
    all += v2;
    all_signed += signed_v2;
  });
  write("stream_all_read_8", 14, all);
  write("stream_all_signed_read_1", 1, all_signed);
  write("stream_garbage_between", 0, "\x01\x02\xfd" + all.substr(0, 200) + "\xfe\x09" + all.substr(200));
}

int main(int argc, char** argv) {
  const std::string what = argc == 3 ? argv[1] : "";
  if (what != "dds" && what != "camera_folder" && what != "mavlink") {
    std::fprintf(stderr, "usage: %s dds|camera_folder|mavlink OUTDIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[2];
  std::filesystem::create_directories(out);
  if (what == "dds")
    dds_seeds(out);
  else if (what == "mavlink")
    mavlink_seeds(out);
  else
    camera_folder_seeds(out);
  return 0;
}
