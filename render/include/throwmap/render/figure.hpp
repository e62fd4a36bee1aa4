// The paper's figures. Fig. 2 and Fig. 3 are GL renders; Fig. 6 is a gnuplot (pngcairo)
// plot: three panels of axes, ticks, labels and legends are a plotting tool's job, and
// text in GL would need a font rasteriser. Animation frames are GL renders, assembled
// into a GIF / MP4 by ffmpeg when it is installed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "throwmap/render/render_request.hpp"

namespace throwmap::render {

// Fig. 2: the SRM's x-z cross-section, the samples with |y_B - slab_y| <= half_width,
// seen orthographically from -y, with the setup and velocity paths of the end effector
// and a 10 cm grid in the slab's plane. Needs sources.srm; the track is optional.
struct Fig2Options {
  double slab_y = -0.2145;  // the right shoulder (the paper)
  double half_width = 0.005;
};
Scene fig2_scene(const SceneSources& sources, int width, int height, const Fig2Options& options = {});

// Fig. 3: left, the robot (shells) at the release pose with the SRM and the trajectory;
// right, the collision geometry (proxies) in the same pose and camera.
Image render_fig3(Renderer& renderer, const SceneSources& sources, int width, int height,
                  CameraPreset preset = CameraPreset::kOblique);

// Fig. 6: commanded vs measured position, velocity and acceleration of `joint` (three
// panels) as PNG bytes, drawn by gnuplot. RenderError kToolMissing without gnuplot.
std::string fig6_png(const SimulationTrack& simulation, const std::string& joint, int width, int height);

struct AnimationOptions {
  std::filesystem::path frames_dir;  // frame_00000.png ...
  std::filesystem::path video;       // empty: frames only; .gif or .mp4 through ffmpeg
  double fps = 30.0;
  int width = 960, height = 540;
  CameraPreset preset = CameraPreset::kOblique;
  double tail_s = 0.3;  // seconds shown after the landing
};
struct AnimationResult {
  int frames = 0;
  std::vector<std::filesystem::path> files;  // frames, then the video when written
};
// The simulated throw, robot at the measured joints, the ball held then flying with its
// trail, the target. Needs sources.simulation with its series; the track gives the
// joints the simulation does not record (else the home pose).
AnimationResult export_animation(Renderer& renderer, const SceneSources& sources, const AnimationOptions& options);

// Runs an external tool (argv[0] looked up on PATH) with stdout/stderr to `log`;
// RenderError kToolMissing when it is not installed, kToolFailed on a non-zero exit.
void run_tool(const std::vector<std::string>& argv, const std::filesystem::path& log);

}  // namespace throwmap::render
