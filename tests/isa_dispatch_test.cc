// The run-time choice of the kernels' instruction-set path (common/cpu/cpu_isa.h,
// common/nn/kernels.h), from outside the process: camrl_kernels_selftest on this CPU and on
// QEMU user-mode CPU models without AVX (Nehalem, qemu64) and without AVX-512 (Haswell),
// CAMRL_ISA's refusals, and the disassembly of the binaries: no AVX instruction outside the
// kernel units' own functions, so a CPU without AVX never meets one.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <regex>
#include <set>
#include <string>

#include "common/cpu/cpu_isa.h"

namespace {

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

Result Shell(const std::string& command) {
  Result r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

const std::string kSelftest = CAMRL_KERNELS_SELFTEST_BIN;

bool HaveQemu() { return Shell("command -v qemu-x86_64").code == 0; }

// The selftest under `env` (e.g. "CAMRL_ISA=avx2"), on QEMU's `cpu` model unless empty.
Result Selftest(const std::string& env, const std::string& cpu) {
  std::string cmd = "env -u CAMRL_ISA " + env + " ";
  if (!cpu.empty()) cmd += "qemu-x86_64 -cpu " + cpu + " ";
  return Shell(cmd + kSelftest);
}

TEST(IsaDispatch, SelftestTakesTheBestPathOfThisCpu) {
  const camrl::cpu::Isa best = camrl::cpu::CpuSupports(camrl::cpu::Isa::kAvx512) ? camrl::cpu::Isa::kAvx512
                               : camrl::cpu::CpuSupports(camrl::cpu::Isa::kAvx2) ? camrl::cpu::Isa::kAvx2
                                                                                 : camrl::cpu::Isa::kBaseline;
  const Result r = Selftest("", "");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(std::string("isa: ") + camrl::cpu::IsaName(best) + "\nok\n"), std::string::npos)
      << r.output;
}

TEST(IsaDispatch, CamrlIsaForcesEveryPathThisCpuRunsAndRefusesTheOthers) {
  for (camrl::cpu::Isa isa : {camrl::cpu::Isa::kBaseline, camrl::cpu::Isa::kAvx2, camrl::cpu::Isa::kAvx512}) {
    const std::string name = camrl::cpu::IsaName(isa);
    const Result r = Selftest("CAMRL_ISA=" + name, "");
    if (camrl::cpu::CpuSupports(isa)) {
      EXPECT_EQ(r.code, 0) << name << ": " << r.output;
      EXPECT_NE(r.output.find("isa: " + name + "\nok\n"), std::string::npos) << r.output;
    } else {
      EXPECT_EQ(r.code, 2) << name << ": " << r.output;
      EXPECT_NE(r.output.find("CAMRL_ISA=" + name + ": this CPU lacks"), std::string::npos) << r.output;
    }
  }
  const Result r = Selftest("CAMRL_ISA=sse9", "");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("CAMRL_ISA=sse9: unknown path (use baseline, avx2 or avx512)"),
            std::string::npos) << r.output;
}

TEST(IsaDispatch, CamrlRefusesABadCamrlIsaBeforeAnyCommandButAnswersHelp) {
  const Result r = Shell("CAMRL_ISA=avx1024 " CAMRL_TEST_CAMRL_BIN " bench nn --seconds 0.05");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("camrl: CAMRL_ISA=avx1024: unknown path"), std::string::npos) << r.output;
  EXPECT_EQ(Shell("CAMRL_ISA=avx1024 " CAMRL_TEST_CAMRL_BIN " bench nn --help").code, 0);
}

TEST(IsaDispatch, CpusWithoutAvxTakeTheBaselinePath) {
  if (!HaveQemu()) GTEST_SKIP() << "qemu-x86_64 not installed (Debian package qemu-user)";
  for (const char* cpu : {"qemu64", "Nehalem"}) {
    const Result r = Selftest("", cpu);
    EXPECT_EQ(r.code, 0) << cpu << ": " << r.output;
    EXPECT_NE(r.output.find("isa: baseline\nok\n"), std::string::npos) << cpu << ": " << r.output;
    const Result forced = Selftest("CAMRL_ISA=avx2", cpu);
    EXPECT_EQ(forced.code, 2) << cpu << ": " << forced.output;
    EXPECT_NE(forced.output.find("this CPU lacks the instructions of that path (it runs: baseline)"),
              std::string::npos) << forced.output;
  }
}

TEST(IsaDispatch, HaswellTakesTheAvx2PathAndRefusesAvx512) {
  if (!HaveQemu()) GTEST_SKIP() << "qemu-x86_64 not installed (Debian package qemu-user)";
  Result r = Selftest("", "Haswell");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("isa: avx2\nok\n"), std::string::npos) << r.output;
  r = Selftest("CAMRL_ISA=baseline", "Haswell");
  EXPECT_NE(r.output.find("isa: baseline\nok\n"), std::string::npos) << r.output;
  r = Selftest("CAMRL_ISA=avx512", "Haswell");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("it runs: avx2"), std::string::npos) << r.output;
}

// Functions of `binary` that hold AVX / AVX-512 instructions (VEX or EVEX encoded: a 'v'
// mnemonic, or a ymm, zmm or mask register) outside the kernel units, whose code is named
// isa_avx2 / isa_avx512* (their functions) and EigenAvx2 / EigenAvx512 (their Eigen).
std::set<std::string> AvxOutsideKernelUnits(const std::string& binary, int* functions) {
  FILE* p = popen(("objdump -d --no-show-raw-insn -C '" + binary + "'").c_str(), "r");
  std::set<std::string> bad;
  *functions = 0;
  if (p == nullptr) return bad;
  const std::regex header(R"(^[0-9a-f]+ <(.*)>:$)");
  const std::regex insn(R"(^\s+[0-9a-f]+:\s+(\S+)\s*(.*)$)");
  const std::regex allowed(R"(isa_avx2|isa_avx512|EigenAvx2|EigenAvx512)");
  std::string symbol;
  bool symbol_allowed = false;
  char line[8192];
  while (fgets(line, sizeof line, p) != nullptr) {
    std::string s(line);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    std::smatch m;
    if (std::regex_match(s, m, header)) {
      symbol = m[1];
      symbol_allowed = std::regex_search(symbol, allowed);
      ++*functions;
      continue;
    }
    if (symbol_allowed || !std::regex_match(s, m, insn)) continue;
    const std::string mnemonic = m[1], operands = m[2];
    const bool vex = mnemonic[0] == 'v' && mnemonic != "verr" && mnemonic != "verw";
    if (vex || operands.find("%ymm") != std::string::npos ||
        operands.find("%zmm") != std::string::npos ||
        std::regex_search(operands, std::regex(R"(%k[0-7])")))
      bad.insert(symbol + ": " + mnemonic + " " + operands);
  }
  pclose(p);
  return bad;
}

void ExpectNoAvxOutsideKernelUnits(const std::string& binary) {
  int functions = 0;
  const std::set<std::string> bad = AvxOutsideKernelUnits(binary, &functions);
  ASSERT_GT(functions, 100) << "objdump read nothing of " << binary;
  std::string list;
  int shown = 0;
  for (const std::string& b : bad)
    if (shown++ < 20) list += "  " + b + "\n";
  EXPECT_TRUE(bad.empty()) << bad.size() << " AVX instructions in baseline code of " << binary
                           << ", for example:\n" << list;
}

TEST(IsaDispatch, SelftestHasNoAvxInstructionsOutsideTheKernelUnits) {
  if (Shell("command -v objdump").code != 0) GTEST_SKIP() << "objdump not installed (binutils)";
  ExpectNoAvxOutsideKernelUnits(kSelftest);
}

TEST(IsaDispatch, TheKernelUnitsDoHoldTheirVectorCode) {
  // The check above must see the vector code where it is allowed, or it proves nothing.
  if (Shell("command -v objdump").code != 0) GTEST_SKIP() << "objdump not installed (binutils)";
  const Result r = Shell("objdump -d --no-show-raw-insn -C '" + kSelftest + "' | grep -c zmm");
  EXPECT_GT(std::atoi(r.output.c_str()), 100) << r.output;
}

#if CAMRL_PORTABLE_BUILD
// The whole engine, not only the kernels, on a CPU without AVX: a few DDQN and DDPG updates
// and inferences (about 25 s under QEMU's emulation).
TEST(IsaDispatch, PortableCamrlTrainsOnACpuWithoutAvx) {
  if (!HaveQemu()) GTEST_SKIP() << "qemu-x86_64 not installed (Debian package qemu-user)";
  const Result r = Shell("env -u CAMRL_ISA qemu-x86_64 -cpu Nehalem " CAMRL_TEST_CAMRL_BIN
                         " bench nn --seconds 0.05 --json 2>/dev/null | tail -1");
  // The exit code is tail's; a crash shows as a missing JSON line.
  EXPECT_NE(r.output.find("\"isa\": \"baseline\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"ddqn_updates_per_s\""), std::string::npos) << r.output;
}

TEST(IsaDispatch, PortableCamrlHasNoAvxInstructionsOutsideTheKernelUnits) {
  if (Shell("command -v objdump").code != 0) GTEST_SKIP() << "objdump not installed (binutils)";
  ExpectNoAvxOutsideKernelUnits(CAMRL_TEST_CAMRL_BIN);
}
#endif

}  // namespace
