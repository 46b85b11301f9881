#include "plugin_file.hpp"

#include <elf.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>

namespace sqdem::registry {

namespace {

bool read_at(std::ifstream& in, std::uint64_t offset, void* out, std::size_t bytes) {
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(static_cast<char*>(out), static_cast<std::streamsize>(bytes));
  return static_cast<std::size_t>(in.gcount()) == bytes;
}

PluginFileAbi not_elf(std::string why) {
  PluginFileAbi r;
  r.problem = std::move(why);
  return r;
}

}  // namespace

PluginFileAbi read_plugin_file_abi(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return not_elf("cannot be read");
  Elf64_Ehdr header{};
  if (!read_at(in, 0, &header, sizeof header) || std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0)
    return not_elf("is not a shared library (no ELF header)");
  if (header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_ident[EI_DATA] != ELFDATA2LSB ||
      header.e_machine != EM_X86_64)
    return not_elf("is an ELF file for another machine (not 64-bit x86-64)");
  if (header.e_type != ET_DYN) return not_elf("is an ELF file but not a shared library");
  if (header.e_shentsize != sizeof(Elf64_Shdr) || header.e_shstrndx >= header.e_shnum)
    return not_elf("is a shared library without a readable section table");

  std::vector<Elf64_Shdr> sections(header.e_shnum);
  if (!read_at(in, header.e_shoff, sections.data(), sections.size() * sizeof(Elf64_Shdr)))
    return not_elf("is a truncated shared library (section table)");
  const Elf64_Shdr& names = sections[header.e_shstrndx];
  std::vector<char> strings(names.sh_size + 1, '\0');
  if (!read_at(in, names.sh_offset, strings.data(), names.sh_size))
    return not_elf("is a truncated shared library (section names)");

  PluginFileAbi result;
  result.status = PluginFileAbi::Status::NoSection;
  for (const Elf64_Shdr& s : sections) {
    if (s.sh_name >= names.sh_size || std::strcmp(&strings[s.sh_name], SQDEM_PLUGIN_ABI_SECTION) != 0)
      continue;
    // A record of another size (another ABI version) is read as far as both
    // have fields; abi_version comes first in every version.
    const std::size_t bytes = std::min<std::size_t>(s.sh_size, sizeof(PluginAbi));
    if (s.sh_type == SHT_NOBITS || bytes < sizeof(std::uint32_t) ||
        !read_at(in, s.sh_offset, &result.abi, bytes))
      return not_elf("has a damaged " SQDEM_PLUGIN_ABI_SECTION " section");
    result.status = PluginFileAbi::Status::Found;
    return result;
  }
  return result;
}

}  // namespace sqdem::registry
