// The paper's figures. Fig. 2 (the SRM's cross-section with the hand paths) and Fig. 6
// (joint trajectories) are gnuplot (pngcairo) plots: metric axes, ticks, labels and
// legends are a plotting tool's job, and text in GL would need a font rasteriser. A GL
// scene of Fig. 2 (no axes) stays for the server's /api/render.png. Fig. 3 and the
// animation frames are GL renders, the video assembled by ffmpeg when it is installed.
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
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

// A gnuplot job: a script that reads its data files by relative name and writes
// "figure.png" (pngcairo). Kept apart from running it so that tests can read both.
struct GnuplotJob {
  std::string script;
  std::vector<std::pair<std::string, std::string>> data;  // file name, contents
};
// Runs the job in a private temporary directory and returns the PNG's bytes.
// RenderError kToolMissing without gnuplot, kToolFailed when it fails.
std::string run_gnuplot(const GnuplotJob& job);
// `text` as a gnuplot single-quoted string ('' is a quote inside it; line breaks dropped).
std::string gnuplot_quote(const std::string& text);

// A piece of a polyline, in the slab's frame, either inside the slab (points as given)
// or outside it and projected onto the slab's centre plane (coordinate `axis` set to
// the centre). Pieces are split where the polyline crosses a face, at the crossing.
struct SlabPiece {
  std::vector<Vec3> p;
  bool in_slab = true;
};
// Splits `p` (in the slab's frame) by lo <= p[axis] <= hi. Consecutive pieces share
// their end points (the crossing), so drawn together they are the whole polyline.
std::vector<SlabPiece> split_at_slab(const std::vector<Vec3>& p, int axis, double lo, double hi);

// Everything Fig. 2 draws, in the robot root frame W (x forward, z up; the plot is the
// x-z plane). The slab is |y_B - slab_y| <= half_width in the map's base frame B.
struct Fig2Data {
  Fig2Options options;
  std::vector<Vec3> srm_W;                // map samples in the slab
  std::vector<Vec3> commanded_W;          // the plan's hand path (tip link), every command
  std::vector<Vec3> simulated_W;          // the simulation's measured hand path, every sample
  std::vector<SlabPiece> line_W;          // L_d: in-slab pieces, and projected ones
  double line_y_lo = std::numeric_limits<double>::infinity();  // L_d's extent in y_B
  double line_y_hi = -std::numeric_limits<double>::infinity();
  std::optional<Vec3> commanded_release_W, simulated_release_W;
  std::string method;                     // the plan's request.method, if any
};
// Needs sources.srm; the track (commanded path, L_d) and the simulation (measured path,
// with its series) are optional. InputError("srm") when no sample lies in the slab.
Fig2Data fig2_data(const SceneSources& sources, const Fig2Options& options = {});
GnuplotJob fig2_gnuplot(const Fig2Data& data, int width, int height);
std::string fig2_png(const SceneSources& sources, int width, int height, const Fig2Options& options = {});

// Fig. 3: left, the robot (shells) at the release pose with the SRM and the trajectory;
// right, the collision geometry (proxies) in the same pose and camera.
Image render_fig3(Renderer& renderer, const SceneSources& sources, int width, int height,
                  CameraPreset preset = CameraPreset::kOblique);

// Fig. 6: commanded vs simulated (measured) position, velocity and acceleration of
// `joint`, one column of three panels per run (e.g. the paper's method beside the
// executable one), the rows on common axes. The label names the run in the column title
// and in the legend ("paper commanded"); empty for a single unnamed run.
struct Fig6Run {
  std::string label;
  const SimulationTrack* simulation = nullptr;
};
// InputError("joint") when a run has no series for the joint, ("simulation") for no runs.
GnuplotJob fig6_gnuplot(const std::vector<Fig6Run>& runs, const std::string& joint, int width, int height);
// As PNG bytes, drawn by gnuplot. RenderError kToolMissing without gnuplot.
std::string fig6_png(const std::vector<Fig6Run>& runs, const std::string& joint, int width, int height);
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
