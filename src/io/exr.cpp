// OpenEXR output: a FrameBuffer of slices over the caller's arrays, written
// by OpenEXR's scanline writers (ImfOutputFile for one part,
// ImfMultiPartOutputFile for several).
#include "io/exr.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>

#include "raycast/error.hpp"

namespace raycast {

namespace {

Imf::Header header_for(int width, int height, const ExrPart& part, bool multi) {
  Imf::Header h(width, height);
  h.compression() = Imf::ZIP_COMPRESSION;
  for (const ExrChannel& c : part.channels)
    h.channels().insert(c.name, Imf::Channel(c.uints ? Imf::UINT : Imf::FLOAT));
  if (multi) {
    h.setName(part.name);
    h.setType(Imf::SCANLINEIMAGE);
  }
  return h;
}

Imf::FrameBuffer frame_buffer(int width, const ExrPart& part) {
  Imf::FrameBuffer fb;
  for (const ExrChannel& c : part.channels) {
    // OpenEXR's slices take a non-const base pointer even for writing.
    if (c.uints) {
      char* base = reinterpret_cast<char*>(const_cast<uint32_t*>(c.uints + c.offset));
      fb.insert(c.name, Imf::Slice(Imf::UINT, base, sizeof(uint32_t) * c.stride,
                                   sizeof(uint32_t) * c.stride * static_cast<size_t>(width)));
    } else {
      char* base = reinterpret_cast<char*>(const_cast<float*>(c.floats + c.offset));
      fb.insert(c.name, Imf::Slice(Imf::FLOAT, base, sizeof(float) * c.stride,
                                   sizeof(float) * c.stride * static_cast<size_t>(width)));
    }
  }
  return fb;
}

}  // namespace

void write_exr(const std::string& path, int width, int height, const std::vector<ExrPart>& parts) {
  if (parts.empty()) throw Error(FileLoc{path}, "cannot write an OpenEXR file with no parts");
  if (path == "-") throw Error(FileLoc{path}, "OpenEXR files cannot be written to standard output");
  const std::string temp = path + ".tmp" + std::to_string(getpid());
  try {
    if (parts.size() == 1) {
      Imf::OutputFile file(temp.c_str(), header_for(width, height, parts[0], false));
      file.setFrameBuffer(frame_buffer(width, parts[0]));
      file.writePixels(height);
    } else {
      std::vector<Imf::Header> headers;
      headers.reserve(parts.size());
      for (const ExrPart& p : parts) headers.push_back(header_for(width, height, p, true));
      Imf::MultiPartOutputFile file(temp.c_str(), headers.data(), static_cast<int>(headers.size()));
      for (size_t i = 0; i < parts.size(); ++i) {
        Imf::OutputPart out(file, static_cast<int>(i));
        out.setFrameBuffer(frame_buffer(width, parts[i]));
        out.writePixels(height);
      }
    }
  } catch (const std::exception& e) {
    std::remove(temp.c_str());
    throw Error(FileLoc{path}, std::string("cannot write the OpenEXR file: ") + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw Error(FileLoc{path}, "cannot write the OpenEXR file: " + ec.message());
  }
}

}  // namespace raycast
