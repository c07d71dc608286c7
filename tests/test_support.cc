#include "test_support.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace satstereo::test {

namespace fs = std::filesystem;

std::string DataDir() {
  const char* env = std::getenv("SATSTEREO_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : SATSTEREO_DEFAULT_DATA_DIR;
}

std::string DataPath(const std::string& relative) {
  const fs::path p = fs::path(DataDir()) / relative;
  std::error_code ec;
  return fs::exists(p, ec) ? fs::absolute(p).string() : "";
}

bool InCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

TempDir::TempDir() {
  std::string pattern = (fs::temp_directory_path() / "satstereo-test-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
  // World-traversable so that RunUnprivileged children can reach folders inside.
  ::chmod(path_.c_str(), 0755);
}

TempDir::~TempDir() {
  std::error_code ec;
  // Restore write permission on sub-folders made read-only by a test, then remove everything.
  for (auto it = fs::recursive_directory_iterator(path_, ec); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory(ec)) fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
  }
  fs::remove_all(path_, ec);
}

std::vector<std::string> TempDir::List() const {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(path_)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {
std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// In a forked child: exec `program` with the arguments.
[[noreturn]] void ExecProgram(std::string program, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(program.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(program.c_str(), argv.data());
  ::_exit(127);
}

// In a forked child: exec the binary under test with the arguments.
[[noreturn]] void ExecCli(const std::vector<std::string>& args) { ExecProgram(SATSTEREO_CLI_PATH, args); }

int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

std::string CliPath() { return SATSTEREO_CLI_PATH; }

std::string FileBytes(const std::string& path) { return ReadAll(path); }

void CopyTruncated(const std::string& source, const std::string& path, double fraction) {
  fs::copy_file(source, path);
  fs::resize_file(path, static_cast<std::uintmax_t>(static_cast<double>(fs::file_size(source)) * fraction));
}

std::string RunOutputBytes(const std::string& path) {
  std::string bytes = FileBytes(path);
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".las") == 0 && bytes.size() >= 94) {
    std::fill(bytes.begin() + 90, bytes.begin() + 94, '\0');  // file creation day and year
  }
  return bytes;
}

::testing::AssertionResult ThrowsError(const std::function<void()>& f, ErrorCategory category,
                                       const std::vector<std::string>& contains) {
  try {
    f();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (e.category() != category) {
      return ::testing::AssertionFailure()
             << "threw " << EnumName(e.category()) << " (expected " << EnumName(category) << "): " << what;
    }
    for (const std::string& c : contains) {
      if (what.find(c) == std::string::npos) {
        return ::testing::AssertionFailure() << "the message \"" << what << "\" does not hold \"" << c << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a std::exception, not an Error: " << e.what();
  }
  return ::testing::AssertionFailure() << "nothing was thrown (expected " << EnumName(category) << ")";
}

int SpawnCli(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ExecCli(args);
  }
  return pid;
}

int WaitCli(int pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return ExitCode(status);
}

CommandResult RunCli(const std::vector<std::string>& args) { return RunCli(args, ""); }

CommandResult RunCli(const std::vector<std::string>& args, const std::string& stdin_text) {
  return RunCliWithLimit(args, -1, 0, stdin_text);
}

namespace {

// Runs `program` (the CLI when empty) in a child with the files as its standard streams.
CommandResult RunChild(const std::string& program, const std::vector<std::string>& args, int resource,
                       unsigned long long limit, const std::string& stdin_text) {
  TempDir dir;
  const std::string out_path = dir.File("stdout");
  const std::string err_path = dir.File("stderr");
  const std::string in_path = dir.File("stdin");
  {
    std::ofstream in(in_path, std::ios::binary);
    in << stdin_text;
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = ::open(in_path.c_str(), O_RDONLY);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::dup2(in, 0);
    if (resource >= 0) {
      const rlimit r{static_cast<rlim_t>(limit), static_cast<rlim_t>(limit)};
      if (::setrlimit(resource, &r) != 0) ::_exit(254);
    }
    if (program.empty()) ExecCli(args);
    ExecProgram(program, args);
  }
  CommandResult result;
  result.exit_code = WaitCli(pid);
  result.out = ReadAll(out_path);
  result.err = ReadAll(err_path);
  return result;
}

}  // namespace

CommandResult RunCliWithLimit(const std::vector<std::string>& args, int resource, unsigned long long limit,
                              const std::string& stdin_text) {
  return RunChild("", args, resource, limit, stdin_text);
}

CommandResult RunProgram(const std::string& program, const std::vector<std::string>& args) {
  return RunChild(program, args, -1, 0, "");
}

int RunUnprivileged(int (*body)(const std::string&), const std::string& argument) {
  if (::geteuid() != 0) return body(argument);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(255);
    ::_exit(body(argument) & 0xff);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) == 255) return -1;
  return WEXITSTATUS(status);
}

TempDir* NewTinyCity() {
  auto* dir = new TempDir;
  const CommandResult r =
      RunCli({"synth", "--out", dir->path(), "--preset", "tiny", "--views", "3", "--seed", "7", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir;
}

}  // namespace satstereo::test
