#include "io/checkpoint.hpp"

#include <cstdio>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace gg {
namespace {

constexpr char kMagic[8] = {'G', 'G', 'C', 'K', 'P', 'T', '0', '1'};

std::uint32_t crc32(const std::string& data) {
    static std::uint32_t table[256] = {};
    if (table[1] == 0)
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            table[i] = c;
        }
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : data) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

} // namespace

void CheckpointWriter::put_bytes(const std::string& name, const void* data, std::size_t bytes) {
    const auto len = static_cast<std::uint32_t>(name.size());
    const auto size = static_cast<std::uint64_t>(bytes);
    buffer_.append(reinterpret_cast<const char*>(&len), sizeof(len));
    buffer_.append(name);
    buffer_.append(reinterpret_cast<const char*>(&size), sizeof(size));
    buffer_.append(static_cast<const char*>(data), bytes);
}

void CheckpointWriter::commit(const std::string& path) const {
    std::string all(kMagic, sizeof(kMagic));
    all += buffer_;
    const std::uint32_t crc = crc32(all);
    all.append(reinterpret_cast<const char*>(&crc), sizeof(crc));
    const std::string tmp = path + ".tmp";
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw IoError(fmt::format("checkpoint: cannot write '{}'", tmp));
    const bool ok = std::fwrite(all.data(), 1, all.size(), f) == all.size() && std::fflush(f) == 0 &&
                    fsync(fileno(f)) == 0;
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str()); // the previous checkpoint, if any, is untouched
        throw IoError(fmt::format("checkpoint: cannot write '{}' (disk full or not writable); the previous "
                                  "checkpoint, if any, is intact",
                                  path));
    }
}

CheckpointReader::CheckpointReader(const std::string& path) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(fmt::format("checkpoint: cannot read '{}' (missing or unreadable)", path));
    // Only a regular file that starts as a checkpoint is read whole (issue 34: --resume /dev/zero
    // read without bound).
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw ConfigError(fmt::format("checkpoint: '{}' is not a regular file", path));
    char head[sizeof(kMagic)] = {};
    in.read(head, sizeof head);
    if (in.gcount() != static_cast<std::streamsize>(sizeof head) || std::memcmp(head, kMagic, sizeof head) != 0)
        throw ConfigError(fmt::format("checkpoint: '{}' is not a granular-gas checkpoint", path));
    in.seekg(0);
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string all = ss.str();
    if (all.size() < sizeof(kMagic) + 4 || all.compare(0, sizeof(kMagic), kMagic, sizeof(kMagic)) != 0)
        throw ConfigError(fmt::format("checkpoint: '{}' is not a granular-gas checkpoint", path));
    std::uint32_t stored;
    std::memcpy(&stored, all.data() + all.size() - 4, 4);
    if (crc32(all.substr(0, all.size() - 4)) != stored)
        corrupt("checksum mismatch (truncated or damaged file)");
    std::size_t pos = sizeof(kMagic);
    const std::size_t end = all.size() - 4;
    while (pos < end) {
        std::uint32_t len;
        std::uint64_t size;
        if (end - pos < sizeof(len)) corrupt("truncated record header");
        std::memcpy(&len, all.data() + pos, sizeof(len));
        pos += sizeof(len);
        if (end - pos < len + sizeof(size)) corrupt("truncated record name");
        std::string name = all.substr(pos, len);
        pos += len;
        std::memcpy(&size, all.data() + pos, sizeof(size));
        pos += sizeof(size);
        if (end - pos < size) corrupt("truncated record '" + name + "'");
        records_[name] = all.substr(pos, size);
        pos += size;
    }
}

const std::string& CheckpointReader::record(const std::string& name) const {
    auto it = records_.find(name);
    if (it == records_.end()) corrupt("record '" + name + "' is missing");
    return it->second;
}

void CheckpointReader::corrupt(const std::string& what) const {
    throw ConfigError(fmt::format("checkpoint: '{}' is corrupt: {}", path_, what));
}

} // namespace gg
