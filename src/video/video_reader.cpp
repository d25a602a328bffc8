#include "fieldline/video/video_reader.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace fieldline::video {

namespace {

// FFmpeg's messages would go to stderr, and the library never prints: they are kept instead (the
// last error of this thread), so that an error can say what FFmpeg said (e.g. "moov atom not found").
thread_local std::string t_last_log;

extern "C" void keep_log(void*, int level, const char* format, va_list arguments) {
  if (level > AV_LOG_ERROR) return;
  char text[256];
  std::vsnprintf(text, sizeof text, format, arguments);
  std::string line = text;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) line.pop_back();
  if (!line.empty()) t_last_log = line;
}

void silence_ffmpeg() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(keep_log); });
}

std::string error_text(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

// FFmpeg's own explanation, when it gave one since `t_last_log` was cleared.
std::string with_log(std::string message) {
  if (!t_last_log.empty() && message.find(t_last_log) == std::string::npos) message += " (" + t_last_log + ")";
  return message;
}

void check_frame_size(long long width, long long height) {
  if (width <= 0 || height <= 0) throw VideoError("the video stream has no frame size");
  if (width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels) {
    throw VideoError("frame size " + std::to_string(width) + "x" + std::to_string(height) + " is over the limit (" +
                     std::to_string(kMaxImageSide) + " px a side, " + std::to_string(kMaxImagePixels) + " px)");
  }
}

// Limited-range (MPEG, 16..235 luma, 16..240 chroma) to full-range (JPEG) samples, as tables.
struct RangeTables {
  std::array<std::uint8_t, 256> luma{}, chroma{};
  RangeTables() {
    for (int v = 0; v < 256; ++v) {
      const double y = std::round((v - 16) * 255.0 / 219.0);
      const double c = std::round((v - 128) * 255.0 / 224.0 + 128.0);
      luma[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(std::clamp(y, 0.0, 255.0));
      chroma[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(std::clamp(c, 0.0, 255.0));
    }
  }
};

const RangeTables& range_tables() {
  static const RangeTables tables;
  return tables;
}

bool is_full_range(const AVFrame& frame) {
  switch (frame.format) {
    case AV_PIX_FMT_YUVJ420P:
    case AV_PIX_FMT_YUVJ422P:
    case AV_PIX_FMT_YUVJ444P:
    case AV_PIX_FMT_GRAY8: return true;
    default: return frame.color_range == AVCOL_RANGE_JPEG;
  }
}

// Planar 8-bit YUV with chroma subsampled 2:1 horizontally (4:2:0 or 4:2:2): the layouts that
// convert to grey8 and yuyv8 by copying and table look-ups, without swscale. 0 = not one of them;
// else the vertical chroma subsampling shift + 1.
int planar_yuv_layout(int format) {
  switch (format) {
    case AV_PIX_FMT_YUV420P:
    case AV_PIX_FMT_YUVJ420P: return 2;
    case AV_PIX_FMT_YUV422P:
    case AV_PIX_FMT_YUVJ422P: return 1;
    default: return 0;
  }
}

int sws_matrix(const AVFrame& frame) {
  switch (frame.colorspace) {
    case AVCOL_SPC_BT709: return SWS_CS_ITU709;
    case AVCOL_SPC_BT2020_NCL:
    case AVCOL_SPC_BT2020_CL: return SWS_CS_BT2020;
    default: return SWS_CS_ITU601;  // SD video, JPEG, and streams that do not say
  }
}

AVPixelFormat av_format_of(PixelFormat format) {
  switch (format) {
    case PixelFormat::grey8: return AV_PIX_FMT_GRAY8;
    case PixelFormat::rgb8: return AV_PIX_FMT_RGB24;
    case PixelFormat::yuyv8: return AV_PIX_FMT_YUYV422;
    default: return AV_PIX_FMT_NONE;
  }
}

}  // namespace

// ---- VideoReader ---------------------------------------------------------------------------

struct VideoReader::State {
  ReaderOptions options;
  VideoInfo info;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  SwsContext* sws = nullptr;
  int sws_source_format = AV_PIX_FMT_NONE, sws_width = 0, sws_height = 0, sws_range = -1, sws_space = -1;
  int stream_index = -1;
  AVRational time_base{0, 1};
  double start_time = 0;        // the stream's first timestamp, seconds
  std::int64_t next_index = 0;  // frames returned (read or skipped) so far
  double last_pts = 0;
  bool have_last_pts = false;
  bool draining = false;  // the decoder has been told that no packet follows
  bool finished = false;
  std::string damage;  // what stopped the demuxing, thrown once the decoder's last frames are out

  ~State() {
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    avformat_close_input(&format);
  }

  [[noreturn]] void fail(const std::string& what) {
    finished = true;
    throw VideoError(with_log(what));
  }

  void start_draining(std::string why) {
    if (damage.empty()) damage = std::move(why);
    draining = true;
    avcodec_send_packet(codec, nullptr);
  }

  // One packet of the video stream into the decoder, or the end of the stream.
  void feed() {
    for (;;) {
      const int status = av_read_frame(format, packet);
      if (status == AVERROR_EOF) {
        if (format->pb && format->pb->error < 0) {
          start_draining("read error: " + error_text(format->pb->error));
        } else {
          start_draining("");
        }
        return;
      }
      if (status < 0) {
        start_draining("read error: " + error_text(status));
        return;
      }
      if (packet->stream_index != stream_index) {
        av_packet_unref(packet);
        continue;
      }
      // av_get_packet marks a packet that the file ended inside of.
      const bool corrupt = (packet->flags & AV_PKT_FLAG_CORRUPT) != 0;
      if (corrupt) {
        av_packet_unref(packet);
        start_draining("truncated or corrupt data");
        return;
      }
      const int sent = avcodec_send_packet(codec, packet);
      av_packet_unref(packet);
      if (sent < 0 && sent != AVERROR(EAGAIN)) start_draining("the decoder refused the data: " + error_text(sent));
      return;
    }
  }

  // A frame in `frame`, or false at the end of a whole stream; throws at damage.
  bool decode_next() {
    if (finished) return false;
    t_last_log.clear();
    for (;;) {
      const int status = avcodec_receive_frame(codec, frame);
      if (status == 0) break;
      if (status == AVERROR_EOF) {
        finished = true;
        if (!damage.empty()) fail(damage + " after frame " + std::to_string(next_index));
        check_complete();
        return false;
      }
      if (status != AVERROR(EAGAIN))
        fail("the decoder failed after frame " + std::to_string(next_index) + ": " + error_text(status));
      if (draining) fail("the decoder wants data after the end of the stream");
      feed();
    }
    if (frame->decode_error_flags != 0 || (frame->flags & AV_FRAME_FLAG_CORRUPT) != 0) {
      fail("frame " + std::to_string(next_index) + " is damaged (the decoder found errors in it)");
    }
    check_frame_size(frame->width, frame->height);
    if (options.format == PixelFormat::yuyv8 && frame->width % 2 != 0) {
      fail("frame " + std::to_string(next_index) + " has an odd width (" + std::to_string(frame->width) +
           "), which yuyv8 cannot hold");
    }
    return true;
  }

  // At the end: a container that lists more frames, or a longer duration, than the stream held
  // was cut short (a truncated MKV ends without a read error).
  void check_complete() {
    if (info.frame_count > 0 && next_index < info.frame_count) {
      fail("truncated: the stream ends after " + std::to_string(next_index) + " of the " +
           std::to_string(info.frame_count) + " frames the container lists");
    }
    if (info.frame_count <= 0 && info.duration > 0 && info.fps > 0) {
      const double frame_time = 1.0 / info.fps;
      const double end = have_last_pts ? last_pts - start_time + frame_time : 0;
      if (end + 1.5 * frame_time < info.duration) {
        char text[200];
        std::snprintf(text, sizeof text,
                      "truncated: the stream ends after %lld frames (%.3f s) of the %.3f s the container gives",
                      static_cast<long long>(next_index), end, info.duration);
        fail(text);
      }
    }
  }

  void describe(VideoFrame& out) {
    out.index = next_index++;
    const std::int64_t pts = frame->best_effort_timestamp != AV_NOPTS_VALUE ? frame->best_effort_timestamp : frame->pts;
    out.has_pts = pts != AV_NOPTS_VALUE;
    out.pts = out.has_pts ? static_cast<double>(pts) * av_q2d(time_base) : 0.0;
    if (out.has_pts) {
      last_pts = out.pts;
      have_last_pts = true;
    }
  }

  void convert(Image& image) {
    const int width = frame->width, height = frame->height;
    image.resize(width, height, options.format);
    const int layout = planar_yuv_layout(frame->format);
    const bool full = is_full_range(*frame);
    const RangeTables& tables = range_tables();
    if (options.format == PixelFormat::grey8 && (layout != 0 || frame->format == AV_PIX_FMT_GRAY8)) {
      // The luma plane is the grey image; limited range is stretched to 0..255.
      for (int y = 0; y < height; ++y) {
        const std::uint8_t* source = frame->data[0] + static_cast<std::ptrdiff_t>(y) * frame->linesize[0];
        std::uint8_t* target = image.row(y);
        if (full) {
          std::memcpy(target, source, static_cast<std::size_t>(width));
        } else {
          for (int x = 0; x < width; ++x) target[x] = tables.luma[source[x]];
        }
      }
      return;
    }
    if (options.format == PixelFormat::yuyv8 && layout != 0) {
      // Packing: Y0 U Y1 V per pixel pair; 4:2:0 shares each chroma row between two image rows.
      const int chroma_shift = layout - 1;
      for (int y = 0; y < height; ++y) {
        const std::uint8_t* luma = frame->data[0] + static_cast<std::ptrdiff_t>(y) * frame->linesize[0];
        const std::uint8_t* u = frame->data[1] + static_cast<std::ptrdiff_t>(y >> chroma_shift) * frame->linesize[1];
        const std::uint8_t* v = frame->data[2] + static_cast<std::ptrdiff_t>(y >> chroma_shift) * frame->linesize[2];
        std::uint8_t* target = image.row(y);
        if (full) {
          for (int x = 0; x < width / 2; ++x) {
            target[4 * x] = luma[2 * x];
            target[4 * x + 1] = u[x];
            target[4 * x + 2] = luma[2 * x + 1];
            target[4 * x + 3] = v[x];
          }
        } else {
          for (int x = 0; x < width / 2; ++x) {
            target[4 * x] = tables.luma[luma[2 * x]];
            target[4 * x + 1] = tables.chroma[u[x]];
            target[4 * x + 2] = tables.luma[luma[2 * x + 1]];
            target[4 * x + 3] = tables.chroma[v[x]];
          }
        }
      }
      return;
    }
    // Everything else through swscale, set up again only when the decoded format changes.
    const int range = full ? 1 : 0;
    const int space = sws_matrix(*frame);
    if (!sws || frame->format != sws_source_format || width != sws_width || height != sws_height ||
        range != sws_range || space != sws_space) {
      sws = sws_getCachedContext(sws, width, height, static_cast<AVPixelFormat>(frame->format), width, height,
                                 av_format_of(options.format), SWS_BILINEAR | SWS_ACCURATE_RND, nullptr, nullptr,
                                 nullptr);
      if (!sws) {
        const char* name = av_get_pix_fmt_name(static_cast<AVPixelFormat>(frame->format));
        fail(std::string("cannot convert the decoded pixel format ") + (name ? name : "?") + " to " +
             av_get_pix_fmt_name(av_format_of(options.format)));
      }
      // Output is full range (image.hpp's YUV is JFIF's), BT.601 for RGB.
      sws_setColorspaceDetails(sws, sws_getCoefficients(space), range, sws_getCoefficients(SWS_CS_ITU601), 1, 0,
                               1 << 16, 1 << 16);
      sws_source_format = frame->format;
      sws_width = width;
      sws_height = height;
      sws_range = range;
      sws_space = space;
    }
    std::uint8_t* planes[4] = {image.data(), nullptr, nullptr, nullptr};
    const int strides[4] = {static_cast<int>(image.stride()), 0, 0, 0};
    sws_scale(sws, frame->data, frame->linesize, 0, height, planes, strides);
  }
};

VideoReader::VideoReader(const std::string& path, const ReaderOptions& options) : state_(std::make_unique<State>()) {
  if (av_format_of(options.format) == AV_PIX_FMT_NONE) {
    throw std::invalid_argument("VideoReader: format must be grey8, rgb8 or yuyv8");
  }
  if (options.decoder_threads < 0 || options.decoder_threads > 64) {
    throw std::invalid_argument("VideoReader: decoder_threads must be 0..64, got " +
                                std::to_string(options.decoder_threads));
  }
  silence_ffmpeg();
  t_last_log.clear();
  State& s = *state_;
  s.options = options;
  int status = avformat_open_input(&s.format, path.c_str(), nullptr, nullptr);
  if (status == AVERROR(ENOENT) || status == AVERROR(EACCES) || status == AVERROR(EISDIR) || status == AVERROR(EIO)) {
    throw VideoError("cannot read the file: " + error_text(status));
  }
  if (status < 0) throw VideoError(with_log("not a video file FFmpeg can read: " + error_text(status)));
  status = avformat_find_stream_info(s.format, nullptr);
  if (status < 0) throw VideoError(with_log("cannot read the streams: " + error_text(status)));
  const AVCodec* decoder = nullptr;
  s.stream_index = av_find_best_stream(s.format, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (s.stream_index == AVERROR_STREAM_NOT_FOUND) throw VideoError("no video stream in the file");
  if (s.stream_index < 0 || !decoder) {
    const AVCodecParameters* any = nullptr;
    for (unsigned i = 0; i < s.format->nb_streams; ++i) {
      if (s.format->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_VIDEO) any = s.format->streams[i]->codecpar;
    }
    throw VideoError(std::string("no decoder here for the video codec ") +
                     (any ? avcodec_get_name(any->codec_id) : "(unknown)"));
  }
  AVStream* stream = s.format->streams[s.stream_index];
  for (unsigned i = 0; i < s.format->nb_streams; ++i) {
    if (static_cast<int>(i) != s.stream_index) s.format->streams[i]->discard = AVDISCARD_ALL;
  }
  const AVCodecParameters* parameters = stream->codecpar;
  check_frame_size(parameters->width, parameters->height);  // before the decoder allocates anything
  if (options.format == PixelFormat::yuyv8 && parameters->width % 2 != 0) {
    if (!options.odd_width_as_rgb8) {
      throw VideoError("odd frame width " + std::to_string(parameters->width) + ", which yuyv8 cannot hold");
    }
    s.options.format = PixelFormat::rgb8;
  }
  s.codec = avcodec_alloc_context3(decoder);
  if (!s.codec) throw std::bad_alloc();
  status = avcodec_parameters_to_context(s.codec, parameters);
  if (status < 0) throw VideoError("bad codec parameters: " + error_text(status));
  s.codec->thread_count = options.decoder_threads;
  s.codec->max_pixels = kMaxImagePixels;  // the decoder refuses larger frames itself, mid-stream too
  s.codec->pkt_timebase = stream->time_base;
  // Damage is an error, not something to conceal: the detector would see smeared frames.
  s.codec->err_recognition |= AV_EF_EXPLODE;
  status = avcodec_open2(s.codec, decoder, nullptr);
  if (status < 0)
    throw VideoError(with_log("cannot open the " + std::string(decoder->name) + " decoder: " + error_text(status)));
  s.packet = av_packet_alloc();
  s.frame = av_frame_alloc();
  if (!s.packet || !s.frame) throw std::bad_alloc();

  s.time_base = stream->time_base;
  VideoInfo& info = s.info;
  info.width = parameters->width;
  info.height = parameters->height;
  if (stream->avg_frame_rate.num > 0 && stream->avg_frame_rate.den > 0) info.fps = av_q2d(stream->avg_frame_rate);
  info.frame_count = stream->nb_frames > 0 ? stream->nb_frames : 0;
  if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0) {
    info.duration = static_cast<double>(stream->duration) * av_q2d(stream->time_base);
  } else if (s.format->duration != AV_NOPTS_VALUE && s.format->duration > 0) {
    info.duration = static_cast<double>(s.format->duration) / AV_TIME_BASE;
  }
  if (stream->start_time != AV_NOPTS_VALUE) {
    s.start_time = static_cast<double>(stream->start_time) * av_q2d(stream->time_base);
  } else if (s.format->start_time != AV_NOPTS_VALUE) {
    s.start_time = static_cast<double>(s.format->start_time) / AV_TIME_BASE;
  }
  info.codec = decoder->name;
  info.container = s.format->iformat->name;
}

VideoReader::~VideoReader() = default;
VideoReader::VideoReader(VideoReader&&) noexcept = default;
VideoReader& VideoReader::operator=(VideoReader&&) noexcept = default;

const VideoInfo& VideoReader::info() const { return state_->info; }
PixelFormat VideoReader::format() const { return state_->options.format; }

bool VideoReader::read(Image& image, VideoFrame& frame) {
  if (!state_->decode_next()) return false;
  state_->convert(image);
  state_->describe(frame);
  av_frame_unref(state_->frame);
  return true;
}

bool VideoReader::skip(VideoFrame& frame) {
  if (!state_->decode_next()) return false;
  state_->describe(frame);
  av_frame_unref(state_->frame);
  return true;
}

bool looks_like_video(const std::uint8_t* bytes, std::size_t size) {
  if (!bytes || size == 0) return false;
  silence_ffmpeg();
  const std::size_t used = std::min<std::size_t>(size, 1 << 20);
  std::vector<std::uint8_t> padded(used + AVPROBE_PADDING_SIZE, 0);  // FFmpeg's probes read past the end
  std::memcpy(padded.data(), bytes, used);
  AVProbeData probe{};
  probe.filename = "";
  probe.buf = padded.data();
  probe.buf_size = static_cast<int>(used);
  int score = 0;
  const AVInputFormat* format = av_probe_input_format3(&probe, 1, &score);
  // A container's signature (ftyp, EBML, RIFF AVI, ...) scores the maximum; weak guesses from
  // arbitrary bytes (MP3 frame sync, raw streams) score far lower.
  if (format == nullptr || score <= AVPROBE_SCORE_MAX / 2) return false;
  // FFmpeg reads still images too (its image2 demuxers: png_pipe, gif, ...): those are not videos.
  const std::string name = format->name;
  return name.find("_pipe") == std::string::npos && name.rfind("image2", 0) != 0 && name != "gif" && name != "apng" &&
         name != "ico";
}

// ---- VideoEncoder --------------------------------------------------------------------------

struct VideoEncoder::State {
  std::vector<std::uint8_t> bytes;
  std::int64_t position = 0;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVIOContext* io = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  PixelFormat sws_source = PixelFormat::grey8;
  int quality = 0;
  std::int64_t next_pts = 0;
  bool finished = false;

  ~State() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) avformat_free_context(format);
    if (io) av_freep(&io->buffer);
    avio_context_free(&io);
  }

#if LIBAVFORMAT_VERSION_MAJOR >= 61
  static int write(void* opaque, const std::uint8_t* data, int size){
#else
  static int write(void* opaque, std::uint8_t* data, int size) {
#endif
      State& s = *static_cast<State*>(opaque);
  const std::size_t end = static_cast<std::size_t>(s.position) + static_cast<std::size_t>(size);
  if (end > s.bytes.size()) s.bytes.resize(end);
  std::memcpy(s.bytes.data() + s.position, data, static_cast<std::size_t>(size));
  s.position = static_cast<std::int64_t>(end);
  return size;
}

static std::int64_t
seek(void* opaque, std::int64_t offset, int whence) {
  State& s = *static_cast<State*>(opaque);
  const auto size = static_cast<std::int64_t>(s.bytes.size());
  if (whence == AVSEEK_SIZE) return size;
  std::int64_t target = offset;
  switch (whence & ~AVSEEK_FORCE) {
    case SEEK_SET: break;
    case SEEK_CUR: target += s.position; break;
    case SEEK_END: target += size; break;
    default: return AVERROR(EINVAL);
  }
  if (target < 0) return AVERROR(EINVAL);
  s.position = target;
  return target;
}

void write_packets() {
  for (;;) {
    const int status = avcodec_receive_packet(codec, packet);
    if (status == AVERROR(EAGAIN) || status == AVERROR_EOF) return;
    if (status < 0) throw VideoError("encoding failed: " + error_text(status));
    av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
    packet->stream_index = stream->index;
    const int written = av_interleaved_write_frame(format, packet);  // takes the packet's data
    if (written < 0) throw VideoError("muxing failed: " + error_text(written));
  }
}
};  // namespace fieldline::video

VideoEncoder::VideoEncoder(int width, int height, const EncodeOptions& options) : state_(std::make_unique<State>()) {
  // Wider than the readers' caps, so that tests can make files the reader must refuse.
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535 ||
      static_cast<std::int64_t>(width) * height > 4 * kMaxImagePixels) {
    throw std::invalid_argument("VideoEncoder: frame size " + std::to_string(width) + "x" + std::to_string(height) +
                                " out of range");
  }
  if (!(options.fps > 0 && options.fps <= 1000)) throw std::invalid_argument("VideoEncoder: fps must be in (0, 1000]");
  silence_ffmpeg();
  t_last_log.clear();
  State& s = *state_;
  s.width = width;
  s.height = height;
  if (avformat_alloc_output_context2(&s.format, nullptr, options.container.c_str(), nullptr) < 0 || !s.format) {
    throw VideoError("unknown container " + options.container);
  }
  const AVCodec* encoder = avcodec_find_encoder_by_name(options.codec.c_str());
  if (!encoder) throw VideoError("no encoder " + options.codec + " here");
  s.codec = avcodec_alloc_context3(encoder);
  if (!s.codec) throw std::bad_alloc();
  const AVRational rate = av_d2q(options.fps, 100000);
  s.codec->width = width;
  s.codec->height = height;
  s.codec->framerate = rate;
  s.codec->time_base = av_inv_q(rate);
  // 4:2:0 as cameras and most files have it, whichever range the encoder lists first (limited for
  // MPEG-4 and H.264, full for MJPEG's yuvj420p).
  AVPixelFormat pixel_format = AV_PIX_FMT_NONE;
  for (const AVPixelFormat* f = encoder->pix_fmts; f && *f != AV_PIX_FMT_NONE; ++f) {
    if (*f == AV_PIX_FMT_YUV420P || *f == AV_PIX_FMT_YUVJ420P) {
      pixel_format = *f;
      break;
    }
  }
  if (pixel_format == AV_PIX_FMT_NONE) {
    if (!encoder->pix_fmts) throw VideoError("the encoder " + options.codec + " lists no pixel formats");
    pixel_format = encoder->pix_fmts[0];
  }
  s.codec->pix_fmt = pixel_format;
  s.codec->color_range = pixel_format == AV_PIX_FMT_YUVJ420P ? AVCOL_RANGE_JPEG : AVCOL_RANGE_MPEG;
  s.codec->colorspace = AVCOL_SPC_SMPTE170M;  // BT.601, which the reader assumes for streams that do not say
  if (options.bit_rate > 0) s.codec->bit_rate = options.bit_rate;
  if (options.qscale > 0) {
    s.codec->flags |= AV_CODEC_FLAG_QSCALE;
    s.quality = FF_QP2LAMBDA * options.qscale;
    s.codec->global_quality = s.quality;
  }
  if (s.format->oformat->flags & AVFMT_GLOBALHEADER) s.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* dictionary = nullptr;
  for (const auto& [key, value] : options.codec_options) av_dict_set(&dictionary, key.c_str(), value.c_str(), 0);
  const int opened = avcodec_open2(s.codec, encoder, &dictionary);
  const AVDictionaryEntry* unused = av_dict_get(dictionary, "", nullptr, AV_DICT_IGNORE_SUFFIX);
  const std::string unused_key = unused ? unused->key : "";
  av_dict_free(&dictionary);
  if (opened < 0) throw VideoError(with_log("cannot open the encoder " + options.codec + ": " + error_text(opened)));
  if (!unused_key.empty()) throw VideoError("the encoder " + options.codec + " has no option " + unused_key);

  s.stream = avformat_new_stream(s.format, nullptr);
  if (!s.stream) throw std::bad_alloc();
  avcodec_parameters_from_context(s.stream->codecpar, s.codec);
  s.stream->time_base = s.codec->time_base;
  s.stream->avg_frame_rate = rate;
  constexpr int kBufferSize = 1 << 16;
  auto* buffer = static_cast<std::uint8_t*>(av_malloc(kBufferSize));
  if (!buffer) throw std::bad_alloc();
  s.io = avio_alloc_context(buffer, kBufferSize, 1, &s, nullptr, &State::write, &State::seek);
  if (!s.io) {
    av_free(buffer);
    throw std::bad_alloc();
  }
  s.format->pb = s.io;
  const int header = avformat_write_header(s.format, nullptr);
  if (header < 0)
    throw VideoError(with_log("cannot write the " + options.container + " header: " + error_text(header)));
  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  if (!s.frame || !s.packet) throw std::bad_alloc();
  s.frame->format = pixel_format;
  s.frame->width = width;
  s.frame->height = height;
  s.frame->color_range = s.codec->color_range;
  s.frame->colorspace = s.codec->colorspace;
  if (av_frame_get_buffer(s.frame, 0) < 0) throw std::bad_alloc();
}

VideoEncoder::~VideoEncoder() = default;

void VideoEncoder::add(const ImageView& image) {
  State& s = *state_;
  if (s.finished) throw std::invalid_argument("VideoEncoder::add after finish");
  // Not validate_image: the encoder takes frames over the detectors' caps (see the constructor).
  if (!image.data ||
      image.stride < static_cast<std::ptrdiff_t>(image.width) * (image.format == PixelFormat::rgb8 ? 3 : 1)) {
    throw std::invalid_argument("VideoEncoder::add: no pixels, or a stride shorter than a row");
  }
  if (image.width != s.width || image.height != s.height) {
    throw std::invalid_argument("VideoEncoder::add: frame of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + ", the video is " + std::to_string(s.width) + "x" +
                                std::to_string(s.height));
  }
  if (image.format != PixelFormat::grey8 && image.format != PixelFormat::rgb8) {
    throw std::invalid_argument("VideoEncoder::add: frames must be grey8 or rgb8");
  }
  if (!s.sws || image.format != s.sws_source) {
    s.sws = sws_getCachedContext(s.sws, s.width, s.height, av_format_of(image.format), s.width, s.height,
                                 static_cast<AVPixelFormat>(s.frame->format), SWS_BILINEAR | SWS_ACCURATE_RND, nullptr,
                                 nullptr, nullptr);
    if (!s.sws) throw VideoError("cannot convert frames to the encoder's pixel format");
    const int range = s.codec->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
    sws_setColorspaceDetails(s.sws, sws_getCoefficients(SWS_CS_ITU601), 1, sws_getCoefficients(SWS_CS_ITU601), range, 0,
                             1 << 16, 1 << 16);
    s.sws_source = image.format;
  }
  if (av_frame_make_writable(s.frame) < 0) throw std::bad_alloc();
  const std::uint8_t* planes[4] = {image.data, nullptr, nullptr, nullptr};
  const int strides[4] = {static_cast<int>(image.stride), 0, 0, 0};
  sws_scale(s.sws, planes, strides, 0, s.height, s.frame->data, s.frame->linesize);
  s.frame->pts = s.next_pts++;
  if (s.quality > 0) s.frame->quality = s.quality;
  const int status = avcodec_send_frame(s.codec, s.frame);
  if (status < 0) throw VideoError("encoding failed: " + error_text(status));
  s.write_packets();
}

std::vector<std::uint8_t> VideoEncoder::finish() {
  State& s = *state_;
  if (s.finished) throw std::invalid_argument("VideoEncoder::finish called twice");
  s.finished = true;
  const int status = avcodec_send_frame(s.codec, nullptr);
  if (status < 0) throw VideoError("encoding failed: " + error_text(status));
  s.write_packets();
  const int trailer = av_write_trailer(s.format);
  if (trailer < 0) throw VideoError("cannot write the trailer: " + error_text(trailer));
  avio_flush(s.io);
  return std::move(s.bytes);
}

}  // namespace fieldline::video
