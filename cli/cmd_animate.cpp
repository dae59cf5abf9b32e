// nhtrack animate RUN_DIR --out FILE.mp4|FILE.gif [--fps N] [--speed X] [--size WxH]
//
// Frames: with T0, T1 the run's first and last times, the video has
//   N = ceil((T1 - T0) fps / speed) + 1 frames, frame k showing t_k = min(T0 + k speed / fps, T1),
// so it lasts N / fps seconds and its last frame is the run's end. Each frame is drawn by
// ReplayFrames (Cairo) and piped to ffmpeg as raw video: H.264 (x264 ultrafast, CRF 23) in an
// MP4, or a GIF with a palette made from 16 frames spread over the run. For the MP4 the frames
// are converted here to yuv420p (BT.709, limited range, tagged so), which halves what goes
// through the pipe and spares ffmpeg the conversion:
//   Y  = 16  + ( 47 R + 157 G +  16 B) / 256
//   Cb = 128 + (-26 R -  86 G + 112 B) / 256     (R, G, B of the 2x2 block's mean)
//   Cr = 128 + (112 R - 102 G -  10 B) / 256
// (Kr = 0.2126, Kb = 0.0722 scaled to 219 and 224 levels of 256). The video is written
// to a temporary name beside FILE and renamed into place when ffmpeg has finished.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include "common.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/output.hpp"
#include "replay_cairo.hpp"

namespace fs = std::filesystem;

namespace nhtrack::cli {
namespace {

std::string sh_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

// an ffmpeg that reads raw frames from a pipe
class FfmpegPipe {
 public:
  FfmpegPipe(const std::string& ffmpeg, const char* pix_fmt, const std::string& args, int w, int h, int fps) {
    const std::string cmd = sh_quote(ffmpeg) + " -hide_banner -loglevel error -y -f rawvideo -pix_fmt " + pix_fmt + " -video_size " +
                            std::to_string(w) + "x" + std::to_string(h) + " -framerate " + std::to_string(fps) +
                            " -i pipe:0 " + args;
    p_ = ::popen(cmd.c_str(), "w");
    if (!p_) throw std::runtime_error("cannot start ffmpeg");
  }
  ~FfmpegPipe() {
    if (p_) ::pclose(p_);
  }
  bool write(const unsigned char* data, std::size_t n) { return std::fwrite(data, 1, n, p_) == n; }
  // ffmpeg's exit status (0: the file is complete)
  int close() {
    const int rc = ::pclose(p_);
    p_ = nullptr;
    return rc;
  }

 private:
  FILE* p_ = nullptr;
};

// BGRA (w x h, w and h even) to planar yuv420p in `out` (w h 3 / 2 bytes); plain loops that
// the compiler vectorizes
void bgra_to_yuv420p(const unsigned char* in, int w, int h, std::vector<unsigned char>& out) {
  const std::size_t W = static_cast<std::size_t>(w), H = static_cast<std::size_t>(h);
  out.resize(W * H * 3 / 2);
  unsigned char* const py = out.data();
  unsigned char* const pu = py + W * H;
  unsigned char* const pv = pu + (W / 2) * (H / 2);
  for (std::size_t i = 0; i < W * H; ++i) {
    const unsigned b = in[4 * i], g = in[4 * i + 1], r = in[4 * i + 2];
    py[i] = static_cast<unsigned char>(16 + ((47 * r + 157 * g + 16 * b + 128) >> 8));
  }
  for (std::size_t y = 0; y < H / 2; ++y) {
    const unsigned char* r0 = in + 2 * y * W * 4;
    const unsigned char* r1 = r0 + W * 4;
    for (std::size_t x = 0; x < W / 2; ++x) {
      const std::size_t k = 8 * x;
      const int sb = r0[k] + r0[k + 4] + r1[k] + r1[k + 4];
      const int sg = r0[k + 1] + r0[k + 5] + r1[k + 1] + r1[k + 5];
      const int sr = r0[k + 2] + r0[k + 6] + r1[k + 2] + r1[k + 6];
      // sums of four: divide by 4 * 256
      pu[y * (W / 2) + x] = static_cast<unsigned char>(128 + ((-26 * sr - 86 * sg + 112 * sb + 512) >> 10));
      pv[y * (W / 2) + x] = static_cast<unsigned char>(128 + ((112 * sr - 102 * sg - 10 * sb + 512) >> 10));
    }
  }
}

}  // namespace

int cmd_animate(const AnimateArgs& a) {
  // the arguments first, then the run directory, then the tools
  const std::string ext = fs::path(a.out).extension().string();
  if (ext != ".mp4" && ext != ".gif")
    throw InvalidInput("--out", a.out, "must end in .mp4 or .gif (the container is chosen by the extension)");
  if (a.fps < 1 || a.fps > 120) throw InvalidInput("--fps", std::to_string(a.fps), "must be an integer from 1 to 120");
  if (!(a.speed > 0) || !std::isfinite(a.speed) || a.speed > 1000)
    throw InvalidInput("--speed", format_number(a.speed), "must be > 0 and <= 1000 (simulated seconds per video second)");
  int w = 0, h = 0;
  {
    char x = 0;
    int n = 0;
    if (std::sscanf(a.size.c_str(), "%d%c%d%n", &w, &x, &h, &n) != 3 || x != 'x' || n != static_cast<int>(a.size.size()) ||
        w < 160 || h < 90 || w > 3840 || h > 2160 || w % 2 || h % 2)
      throw InvalidInput("--size", a.size, "must be WxH with even W in [160, 3840] and even H in [90, 2160] (e.g. 1280x720)");
  }
  const ReplayRun run = load_run_dir(a.run_dir, "RUN_DIR");
  const fs::path out(a.out);
  const std::string dir = out.has_parent_path() ? out.parent_path().string() : ".";
  AtomicFileSet files(dir);  // checks the directory
  const std::string ffmpeg = find_on_path("ffmpeg");
  if (ffmpeg.empty()) {
    std::cerr << "nhtrack: animate: ffmpeg not found on PATH (install it with `apt-get install ffmpeg`); nothing written\n";
    return kExitInternal;
  }
  std::signal(SIGPIPE, SIG_IGN);  // a failed ffmpeg is reported by its exit status

  const auto start = std::chrono::steady_clock::now();
  const CairoCachesRelease release_caches;  // after `frames` is gone
  ReplayFrames frames(run, w, h);
  const double t0 = frames.t_begin_s(), t1 = frames.t_end_s();
  // at most kMaxFrames frames (--speed 1e-300 or a corrupt trace time of 1e12 s never ended),
  // counted in double before any is drawn
  constexpr double kMaxFrames = 100000;
  const double frames_d = std::ceil((t1 - t0) * a.fps / a.speed - 1e-9) + 1;
  if (!(frames_d <= kMaxFrames))
    throw InvalidInput("--speed", format_number(a.speed),
                       "gives " + fmt(frames_d, 4) + " frames for t = " + fmt(t0, 6) + " to " + fmt(t1, 6) +
                           " s at " + std::to_string(a.fps) + " fps; at most 100000 frames are made (raise --speed, "
                           "lower --fps, or check the trace's t_s)");
  const long n = static_cast<long>(frames_d);
  auto t_of = [&](long k) { return std::min(t0 + static_cast<double>(k) * a.speed / a.fps, t1); };
  const std::string caption = "replay at " + fmt(a.speed, 4) + "x, " + std::to_string(a.fps) + " fps";
  const std::size_t bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4;
  const std::string tmp = files.temp_path(out.filename().string());
  std::string palette;
  struct Remove {
    std::string p;
    ~Remove() {
      if (!p.empty()) std::remove(p.c_str());
    }
  } remove_palette;
  std::string args;
  if (ext == ".mp4") {
    args = "-an -c:v libx264 -preset ultrafast -crf 23 -colorspace bt709 -color_primaries bt709 -color_trc bt709 "
           "-color_range tv -movflags +faststart -f mp4 " + sh_quote(tmp);
  } else {
    char tmpl[] = "/tmp/nhtrack_palette_XXXXXX.png";
    const int fd = ::mkstemps(tmpl, 4);
    if (fd < 0) throw std::runtime_error("cannot create a temporary palette file");
    ::close(fd);
    palette = remove_palette.p = tmpl;
    {
      FfmpegPipe pg(ffmpeg, "bgra", "-vf palettegen=max_colors=256:stats_mode=full -update 1 -frames:v 1 " + sh_quote(palette), w, h, a.fps);
      for (int k = 0; k < 16; ++k) pg.write(frames.draw(t_of(n * k / 16), caption), bytes);
      if (pg.close() != 0) {
        std::cerr << "nhtrack: animate: ffmpeg failed making the GIF palette (see above); nothing written\n";
        return kExitInternal;
      }
    }
    args = "-i " + sh_quote(palette) + " -lavfi paletteuse=dither=bayer:bayer_scale=4:diff_mode=rectangle -f gif " + sh_quote(tmp);
  }
  const bool yuv = ext == ".mp4";
  FfmpegPipe ff(ffmpeg, yuv ? "yuv420p" : "bgra", args, w, h, a.fps);
  std::vector<unsigned char> buf;
  const bool tty = ::isatty(2) != 0;
  long shown = -1;
  bool ok = true;
  for (long k = 0; k < n && ok; ++k) {
    const unsigned char* f = frames.draw(t_of(k), caption);
    if (yuv) {
      bgra_to_yuv420p(f, w, h, buf);
      ok = ff.write(buf.data(), buf.size());
    } else {
      ok = ff.write(f, bytes);
    }
    if (tty || k + 1 == n || (k + 1) * 10 / n != shown) {
      if (!tty) shown = (k + 1) * 10 / n;
      const int width = 40, fill = static_cast<int>(width * (k + 1) / n);
      std::fprintf(stderr, "%sanimate: [%s%s] %ld/%ld frames%s", tty ? "\r" : "", std::string(fill, '=').c_str(),
                   std::string(width - fill, ' ').c_str(), k + 1, n, tty ? "" : "\n");
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  const int rc = ff.close();
  if (!ok || rc != 0) {
    std::cerr << "nhtrack: animate: ffmpeg failed (exit status "
              << (WIFEXITED(rc) ? std::to_string(WEXITSTATUS(rc)) : "signal " + std::to_string(rc)) << ", see above); nothing written\n";
    return kExitInternal;
  }
  files.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::error_code ec;
  const auto size_b = fs::file_size(a.out, ec);
  std::cout << "wrote " << a.out << ": " << n << " frames at " << a.fps << " fps (" << fmt(static_cast<double>(n) / a.fps, 4)
            << " s of video for t = " << fmt(t0, 4) << " to " << fmt(t1, 6) << " s at " << fmt(a.speed, 4) << "x), "
            << w << "x" << h << ", " << fmt(ec ? 0.0 : static_cast<double>(size_b) / 1e6, 3) << " MB, in "
            << fmt(secs, 3) << " s\n";
  return kExitOk;
}

}  // namespace nhtrack::cli
