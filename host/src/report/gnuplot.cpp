#include "report/gnuplot.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/error.hpp"

extern char **environ;

namespace sc::report {

namespace fs = std::filesystem;

Gnuplot::Gnuplot() {
  std::string tmpl = (fs::temp_directory_path() / "strapcal-plot-XXXXXX").string();
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data()))
    throw Error(sc::ErrorCode::Io,
                std::string("cannot create a temporary directory: ") + std::strerror(errno));
  dir_ = buf.data();
}

Gnuplot::~Gnuplot() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

std::string Gnuplot::data(const std::string &name, const std::string &text) {
  const std::string path = dir_ + "/" + name;
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw Error(sc::ErrorCode::Io, "cannot write plot data " + path);
  return gp_quote(path);
}

std::string Gnuplot::svg(const std::string &commands, int width_px, int height_px) {
  const int n = ++count_;
  const std::string script = dir_ + "/plot" + std::to_string(n) + ".gp";
  const std::string out = dir_ + "/plot" + std::to_string(n) + ".svg";
  const std::string err = dir_ + "/plot" + std::to_string(n) + ".err";
  {
    std::ofstream f(script, std::ios::binary);
    f << "set terminal svg size " << width_px << "," << height_px
      << " dynamic enhanced font 'sans,12' background rgb 'white'\n"
      << "set output " << gp_quote(out) << "\n"
      << "set encoding utf8\n"
      << commands << "\nunset output\n";
    if (!f) throw Error(sc::ErrorCode::Io, "cannot write the gnuplot script " + script);
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::string a0 = "gnuplot", a1 = "-d", a2 = script;
  char *argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc == ENOENT)
    throw Error(sc::ErrorCode::Io,
                "gnuplot not found: the report needs it (Debian package gnuplot-nox)");
  if (rc != 0)
    throw Error(sc::ErrorCode::Io, std::string("cannot start gnuplot: ") + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(sc::ErrorCode::Internal, "waiting for gnuplot failed");
  std::ifstream ef(err);
  std::string line, first;
  while (std::getline(ef, line))
    if (first.empty() && line.find_first_not_of(" \t^") != std::string::npos &&
        line.find("warning") == std::string::npos)
      first = line;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      throw Error(sc::ErrorCode::Io,
                  "gnuplot not found: the report needs it (Debian package gnuplot-nox)");
    throw Error(sc::ErrorCode::Internal,
                "gnuplot failed" + (first.empty() ? std::string() : ": " + first));
  }
  std::ifstream sf(out, std::ios::binary);
  std::stringstream ss;
  ss << sf.rdbuf();
  std::string s = ss.str();
  if (s.find("<svg") == std::string::npos)
    throw Error(sc::ErrorCode::Internal, "gnuplot wrote no SVG");
  return s;
}

std::string inline_svg(const std::string &doc, const std::string &prefix) {
  const auto start = doc.find("<svg");
  if (start == std::string::npos) throw Error(sc::ErrorCode::Internal, "not an SVG document");
  std::string s = doc.substr(start);
  // Prefix every id and every reference to one (#id in xlink:href and url(#id)).
  std::string out;
  out.reserve(s.size() + 1024);
  for (std::size_t i = 0; i < s.size();) {
    if (s.compare(i, 4, "id='") == 0 || s.compare(i, 4, "id=\"") == 0) {
      const bool word = i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t' || s[i - 1] == '\n';
      out.append(s, i, 4);
      i += 4;
      if (word) out += prefix;
      continue;
    }
    if (s[i] == '#' && i > 0 && (s[i - 1] == '\'' || s[i - 1] == '"' || s[i - 1] == '(') &&
        i + 1 < s.size() && (std::isalpha(static_cast<unsigned char>(s[i + 1])) != 0)) {
      // colours are '#rrggbb' / '#RRGGBB': hex digits only, 6 long; ids are not.
      std::size_t j = i + 1;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      const std::string name = s.substr(i + 1, j - i - 1);
      const bool colour =
          name.size() == 6 && name.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos;
      out += '#';
      if (!colour) out += prefix;
      out += name;
      i = j;
      continue;
    }
    out += s[i++];
  }
  return out;
}

std::string gp_quote(const std::string &s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'')
      o += "''";  // gnuplot: a doubled quote inside single quotes
    else if (c == '\n')
      o += ' ';
    else
      o += c;
  }
  return o + "'";
}

}  // namespace sc::report
