#include "common/onnx/onnx_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/frame.h"
#include "common/onnx/onnx_agent.h"

namespace camrl::onnx_model {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("camrl_onnx_model_" + std::to_string(::getpid()) + "_" + name)).string();
}

// frames -> minus the mean -> NCHW -> per-channel spatial mean [N, 3] -> Gemm -> [N, outputs]:
// small enough to compute by hand, and it goes through the same input stage as an export.
void BuildTinyModel(OnnxModelBuilder* b, int outputs, const std::string& env, const std::string& output) {
  b->AddInput(kInputName, {kBatch, kFrameSide, kFrameSide, kFrameChannels});
  b->AddInitializer("mean", {3}, {kChannelMean[0], kChannelMean[1], kChannelMean[2]});
  std::string x = b->AddNode("Sub", {kInputName, "mean"}, "centred");
  x = b->AddNode("Transpose", {x}, "nchw", {OnnxAttribute::Ints("perm", {0, 3, 1, 2})});
  x = b->AddNode("GlobalAveragePool", {x}, "pooled");
  x = b->AddNode("Flatten", {x}, "flat", {OnnxAttribute::Int("axis", 1)});
  std::vector<float> w(std::size_t(outputs) * 3), bias(outputs);
  for (int o = 0; o < outputs; ++o) {
    for (int c = 0; c < 3; ++c) w[o * 3 + c] = float(o + 1) * (c == 0 ? 1.f : c == 1 ? -0.5f : 0.25f);
    bias[o] = 0.1f * o;
  }
  b->AddInitializer("W", {outputs, 3}, w);
  b->AddInitializer("B", {outputs}, bias);
  b->AddNode("Gemm", {x, "W", "B"}, output, {OnnxAttribute::Int("transB", 1)});
  b->AddOutput(output, {kBatch, outputs});
  b->SetMetadata(kMetaEnv, env);
  b->SetMetadata(kMetaActions, "a,b");
}

TEST(OnnxModel, WritesAndReadsBackInputsOutputsAndMetadata) {
  OnnxModelBuilder b("tiny");
  BuildTinyModel(&b, 5, "dcs", kQValuesOutput);
  b.SetMetadata(kMetaActions, "replaced");
  const std::string path = TempPath("tiny.onnx");
  ASSERT_TRUE(b.WriteFile(path).ok());
  auto info = ReadOnnxModelInfo(path);
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->producer, "camrl");
  EXPECT_EQ(info->opset, kOpsetVersion);
  EXPECT_EQ(info->input, kInputName);
  EXPECT_EQ(info->input_dims, (std::vector<std::int64_t>{kBatch, 64, 64, 3}));
  EXPECT_EQ(info->output, kQValuesOutput);
  EXPECT_EQ(info->output_dims, (std::vector<std::int64_t>{kBatch, 5}));
  EXPECT_EQ(info->kind, env::EnvKind::kDcs);
  EXPECT_EQ(info->metadata.at(kMetaActions), "replaced");
  fs::remove(path);
}

TEST(OnnxModel, OpenCvRunsTheInputStageAsDocumented) {
  OnnxModelBuilder b("tiny");
  BuildTinyModel(&b, 5, "dcs", kQValuesOutput);
  const std::string path = TempPath("tiny_cv.onnx");
  ASSERT_TRUE(b.WriteFile(path).ok());
  auto net = OpenCvOnnxNet::Load(path);
  ASSERT_TRUE(net.ok()) << net.status().ToString();
  EXPECT_EQ((*net)->outputs(), 5);
  // Two frames: every pixel (B, G, R) = (10, 200, 131) and (255, 0, 30).
  std::vector<std::uint8_t> frames(2 * kFrameBytes);
  const std::uint8_t px[2][3] = {{10, 200, 131}, {255, 0, 30}};
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < kFramePixels; ++p)
      for (int c = 0; c < 3; ++c) frames[f * kFrameBytes + p * 3 + c] = px[f][c];
  std::vector<float> out;
  const Status fs2 = (*net)->Forward(frames.data(), 2, &out);
  ASSERT_TRUE(fs2.ok()) << fs2.ToString();
  ASSERT_EQ(out.size(), 10u);
  for (int f = 0; f < 2; ++f)
    for (int o = 0; o < 5; ++o) {
      const float b0 = px[f][0] - kChannelMean[0], g = px[f][1] - kChannelMean[1], r = px[f][2] - kChannelMean[2];
      const float want = float(o + 1) * (b0 - 0.5f * g + 0.25f * r) + 0.1f * o;
      EXPECT_NEAR(out[f * 5 + o], want, 1e-3) << f << " " << o;
    }
  // Mean-subtracted tensors give the same.
  std::vector<float> tensors(2 * kFrameBytes), out2;
  FramesToTensor(frames.data(), 2, tensors.data());
  ASSERT_TRUE((*net)->ForwardTensors(tensors.data(), 2, &out2).ok());
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(out[i], out2[i], 1e-4);
  fs::remove(path);
}

TEST(OnnxModel, AgentRefusesAnotherEnvOrOutputsThatDoNotFit) {
  OnnxModelBuilder b("tiny");
  BuildTinyModel(&b, 7, "dcs", kQValuesOutput);  // says dcs, but 7 outputs
  const std::string path = TempPath("misfit.onnx");
  ASSERT_TRUE(b.WriteFile(path).ok());
  auto misfit = LoadOnnxAgent(path, env::EnvKind::kDcs);
  ASSERT_FALSE(misfit.ok());
  EXPECT_NE(misfit.status().message().find("needs 'q_values' with 5"), std::string::npos) << misfit.status().message();
  auto other = LoadOnnxAgent(path, env::EnvKind::kCcs);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("give --env dcs"), std::string::npos) << other.status().message();

  OnnxModelBuilder good("tiny");
  BuildTinyModel(&good, 5, "dcs", kQValuesOutput);
  ASSERT_TRUE(good.WriteFile(path).ok());
  auto agent = LoadOnnxAgent(path, env::EnvKind::kDcs);
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  // Frame (10, 200, 131): q_o = (o + 1) * (-99 - 43 + 0) + 0.1 o, largest at o = 0.
  std::vector<std::uint8_t> frame(kFrameBytes);
  for (int p = 0; p < kFramePixels; ++p) {
    frame[p * 3] = 10;
    frame[p * 3 + 1] = 200;
    frame[p * 3 + 2] = 131;
  }
  env::AgentInput in;
  in.kind = env::EnvKind::kDcs;
  in.n = 1;
  in.frames = frame.data();
  env::Action a = env::Action::Discrete(3);
  ASSERT_TRUE((*agent)->Act(in, &a).ok());
  EXPECT_EQ(a.discrete, 0);
  fs::remove(path);
}

TEST(OnnxModel, RefusesFilesThatAreNoExportedModelInOneLine) {
  const std::string path = TempPath("bad.onnx");
  auto expect_error = [&](const std::string& bytes, const std::string& needle) {
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    auto info = OpenCvOnnxNet::Load(path);
    ASSERT_FALSE(info.ok());
    EXPECT_NE(info.status().message().find(needle), std::string::npos) << info.status().message();
    EXPECT_EQ(info.status().message().find('\n'), std::string::npos) << info.status().message();
  };
  expect_error("", "not an ONNX model");
  expect_error(std::string(1000, '\xff'), "not an ONNX model");
  expect_error("hello, this is a text file\n", "not an ONNX model");
  OnnxModelBuilder b("tiny");
  BuildTinyModel(&b, 5, "dcs", kQValuesOutput);
  const std::string bytes = b.Serialize();
  expect_error(bytes.substr(0, bytes.size() / 3), "not an ONNX model");
  OnnxModelBuilder no_meta("tiny");
  BuildTinyModel(&no_meta, 5, "", kQValuesOutput);
  expect_error(no_meta.Serialize(), "metadata env");
  auto missing = ReadOnnxModelInfo(TempPath("does_not_exist.onnx"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("cannot open"), std::string::npos);
  fs::remove(path);
}

}  // namespace
}  // namespace camrl::onnx_model
