#include "generator/generator.h"

#include <malloc.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_pipeline.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>

#include "dataset/atomic_io.h"
#include "dataset/bop_dataset.h"
#include "dataset/coco.h"
#include "dataset/dataset_info.h"
#include "dataset/dataset_writer.h"
#include "dataset/layout.h"
#include "dataset/manifest.h"
#include "dataset/models.h"
#include "dataset/png_io.h"
#include "dataset/scene_io.h"
#include "generator/progress.h"
#include "generator/scene_plan.h"
#include "occbench/version.h"
#include "renderer/image.h"
#include "util/threads.h"

namespace occ {
namespace {

namespace fs = std::filesystem;

// What the encode stage leaves for one view.
struct ViewResult {
  ImageCamera camera;
  std::vector<GtPose> poses;
  std::vector<GtInfo> infos;
  std::vector<GtEllipse> ellipses;
  std::vector<CocoAnnotation> coco;  // ids filled in by the writer
};

// A scene in the pipeline: its plan, folder and the views' results.
struct SceneJob {
  int scene_id = 0;
  PlannedScene plan;
  fs::path dir;
  std::vector<ViewResult> results;
};

// One view in the pipeline (index -1: a scene of no views, passed on so
// that it is still added).
struct FrameJob {
  std::shared_ptr<SceneJob> scene;
  int index = -1;
  Frame frame;
};

void WriteView(const fs::path& scene_dir, int im_id, const PlannedScene& scene, const Frame& frame,
               PngScratch* png, ViewResult* out) {
  const Camera& cam = scene.views[im_id].camera;
  const ViewAnnotation ann = AnnotateView(frame, cam, scene.instances);
  const int W = frame.width, H = frame.height;
  ImageRgb8 rgb;
  rgb.width = W;
  rgb.height = H;
  rgb.data = frame.rgb;
  WritePng(RgbPath(scene_dir, im_id), rgb, {}, png);
  WritePng(DepthPath(scene_dir, im_id), QuantiseDepth(W, H, frame.depth.data(), kDefaultDepthScale),
           {}, png);
  PngOptions masks;
  masks.rle = true;  // png_io's run-length deflate
  ImageGray8 mask;   // one buffer for every mask of the view
  for (size_t g = 0; g < scene.instances.size(); ++g) {
    MaskImage(W, H, ann.masks[g].data(), &mask);
    WritePng(MaskPath(scene_dir, im_id, static_cast<int>(g)), mask, masks, png);
    MaskImage(W, H, ann.masks_visib[g].data(), &mask);
    WritePng(MaskVisibPath(scene_dir, im_id, static_cast<int>(g)), mask, masks, png);
  }
  out->camera.camera = cam;
  out->camera.depth_scale = kDefaultDepthScale;
  out->poses = ann.poses;
  out->infos = ann.infos;
  out->ellipses = ann.ellipses;
  for (size_t g = 0; g < scene.instances.size(); ++g) {
    const GtInfo& info = ann.infos[g];
    if (info.px_count_visib == 0) continue;
    CocoAnnotation a;
    a.category_id = scene.instances[g].obj_id;
    a.segmentation = EncodeRle(ann.masks_visib[g].data(), H, W);
    // COCO boxes cover whole pixels ([x, x + w) in pixel-edge coordinates,
    // as pycocotools' toBbox gives for the segmentation); BOP's span pixel
    // centres (w = x_max - x_min).
    a.bbox = {info.bbox_visib[0], info.bbox_visib[1], info.bbox_visib[2] + 1,
              info.bbox_visib[3] + 1};
    // The amodal box of the in-image part of the silhouette (mask/), as
    // bop_toolkit's calc_gt_coco.py; scene_gt_info's bbox_obj may leave the
    // image.
    a.bbox_obj = CocoMaskBox(ann.masks[g].data(), H, W);
    a.ignore = info.visib_fract < kBop19VisibGtMin;  // as calc_gt_coco.py
    a.ellipse = ann.ellipses[g].ellipse;
    a.visib_fract = info.visib_fract;
    a.inst_id = scene.instances[g].inst_id;
    out->coco.push_back(a);
  }
}

// The model's group in models_info.json (dataset/models.h): a bundled model's
// name (every shape variant of the procedural cup is "cup"), else the mesh
// file's stem in lower case ("models/Mug_A.obj" -> "mug_a").
std::string ModelCategory(const LibraryModel& m) {
  if (m.file.rfind("procedural:", 0) == 0 ||
      m.spec.source.find_first_of("/.") == std::string::npos) {
    return m.spec.source;
  }
  std::string stem = fs::path(m.spec.source).stem().string();
  for (char& c : stem) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return stem.empty() ? m.spec.source : stem;
}

void WriteModels(DatasetWriter& writer, const ModelSet& models) {
  ModelsInfo info;
  for (size_t k = 0; k < models.models.size(); ++k) {
    const LibraryModel& m = *models.models[k];
    const int obj_id = static_cast<int>(k) + 1;
    PlyMesh ply;
    ply.positions = m.mesh.positions;
    ply.triangles = m.mesh.triangles;
    ply.normals = m.mesh.normals;
    ply.colors = m.mesh.colors;
    ply.uvs = m.mesh.uvs;
    if (!m.mesh.texture_path.empty() && m.mesh.texture_path[0] != '*' &&
        fs::is_regular_file(m.mesh.texture_path)) {
      const std::string name =
          "obj_" + Pad6(obj_id) + fs::path(m.mesh.texture_path).extension().string();
      writer.WriteBytes(std::string(kModelsDirName) + "/" + name,
                        ReadFileBytes(m.mesh.texture_path));
      ply.texture_file = name;
    }
    writer.WriteBytes(ModelPlyPath("", obj_id).generic_string(), EncodePly(ply));
    ModelInfo mi;
    mi.category = ModelCategory(m);
    mi.diameter = m.diameter;
    mi.min = m.bbox_min;
    mi.size = m.bbox_max - m.bbox_min;
    mi.mvee = m.mvee;
    info[obj_id] = mi;
  }
  writer.SetModelsInfo(info);
}

std::string ModelName(const LibraryModel& m) {
  std::string name = m.spec.source;
  const size_t slash = name.find_last_of('/');
  if (slash != std::string::npos) name = name.substr(slash + 1);
  if (m.spec.variant != 0) name += "-v" + std::to_string(m.spec.variant);
  return name;
}

}  // namespace

GenerateSummary Generate(const GeneratorConfig& config, const GenerateOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const ThreadLimit limit(options.threads);
  const int threads = limit.threads();
#ifdef M_TRIM_THRESHOLD
  // Frames, masks and PNG buffers of 0.3 to 10 MB come and go with every
  // view. glibc gives freed blocks over 128 KB (mmap) or over its trim
  // threshold back to the kernel, and each new buffer's first touch then
  // faults its pages in again: half a second of system time on the cups
  // preset (0.6 to 1.1 s, 0.2 s with these settings). Freed memory is kept
  // for the process instead.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif

  // Textures (of model files) and background images are read through
  // OpenImageIO, whose loading takes about 0.5 s of CPU, unless they are
  // TGA files of the kinds renderer/tga.h reads (the bundled duck's): on
  // another thread while the first scene is planned (the textures are read
  // when the renderer first draws their model). Joined before return.
  std::future<void> reader;
  // ('*': an embedded texture, which the renderer skips.)
  auto needs_module = [](const std::string& path) {
    return !path.empty() && path[0] != '*' && !render::ReadsWithoutModule(path);
  };
  ModelLibrary library;
  const ModelSet models = ResolveModels(config, options.origin, &library);
  bool reads_images = config.background.kind == Background::Kind::kImage;
  for (const auto& m : models.models)
    for (const TriangleMesh& part : m->parts) reads_images |= needs_module(part.texture_path);
  if (reads_images) reader = std::async(std::launch::async, render::PreloadImageReader);
  // Only after the config and models are known good does a folder appear.
  DatasetWriter writer(options.out, options.force, config.split);
  Renderer renderer;
  RenderModels render_models(&renderer);
  PlanContext ctx{&config, options.origin, &models, &renderer, &render_models};

  GenerateSummary summary;
  const std::vector<int> scene_ids = options.shard ? ShardScenes(*options.shard, config.scenes)
                                                   : ShardScenes({0, 1}, config.scenes);
  Progress progress(options.progress, static_cast<int>(scene_ids.size()) * config.camera.views,
                    "generate " + config.name +
                        (options.shard ? " shard " + std::to_string(options.shard->index) + "/" +
                                             std::to_string(options.shard->count)
                                       : std::string()));
  // One pipeline over every view of every scene, in order: plan a scene
  // when its first view is due and render its views (serially: the
  // renderer parallelises each frame over tiles, the planner its
  // visibility renders), then annotate, encode and write frames in
  // parallel, then add each scene once its last frame is written. So a
  // scene's planning overlaps the previous scene's encoding, and no scene
  // waits for the last frame of the one before. Scenes are added in order;
  // the bytes depend on no thread count.
  std::mutex writer_mutex;  // the writer between the first and last stages
  size_t next_scene = 0;
  std::shared_ptr<SceneJob> current;
  int next_view = 0;
  auto plan_next = [&]() {
    const int s = scene_ids[next_scene++];
    auto job = std::make_shared<SceneJob>();
    job->scene_id = s;
    job->plan = PlanScene(ctx, s);
    {
      const std::lock_guard<std::mutex> lock(writer_mutex);
      job->dir = writer.CreateSceneDir(s, {"rgb", "depth", "mask", "mask_visib"});
    }
    job->results.resize(job->plan.views.size());
    current = job;
    next_view = 0;
  };
  auto render = [&](tbb::flow_control& fc) -> std::shared_ptr<FrameJob> {
    if (current == nullptr || next_view >= static_cast<int>(current->plan.views.size())) {
      if (next_scene == scene_ids.size()) {
        fc.stop();
        return nullptr;
      }
      plan_next();
      if (current->plan.views.empty()) {
        auto job = std::make_shared<FrameJob>();
        job->scene = current;
        return job;
      }
    }
    const PlannedScene& scene = current->plan;
    const int i = next_view++;
    const PlannedView& view = scene.views[i];
    renderer.SetLayout(render_models.Instances(scene.layout, view.extra, &scene.appearance,
                                               &view.extra_appearance, &scene.plane_appearance));
    ViewSpec spec;
    spec.camera = view.camera;
    spec.width = config.width;
    spec.height = config.height;
    spec.rgb_samples = config.rgb_samples;
    spec.light = view.light;
    spec.background = view.background;
    auto job = std::make_shared<FrameJob>();
    job->scene = current;
    job->index = i;
    job->frame = renderer.Render(spec);
    return job;
  };
  // The PNG codec's scratch, one per thread of the write stage.
  tbb::enumerable_thread_specific<PngScratch> png_scratch;
  auto write = [&](std::shared_ptr<FrameJob> job) {
    if (job->index >= 0) {
      SceneJob& scene = *job->scene;
      WriteView(scene.dir, job->index, scene.plan, job->frame, &png_scratch.local(),
                &scene.results[job->index]);
      job->frame = Frame();  // its buffers freed before the job is passed on
    }
    return job;
  };
  auto add = [&](std::shared_ptr<FrameJob> job) {
    SceneJob& scene = *job->scene;
    const int n = static_cast<int>(scene.results.size());
    if (job->index >= 0) progress.Add(1);
    if (job->index != n - 1) return;  // not the scene's last view
    const int s = scene.scene_id;
    SceneAnnotations ann;
    for (const AnnotatedInstance& a : scene.plan.instances)
      ann.ellipsoids.push_back({a.inst_id, a.obj_id, a.mvee_w});
    std::vector<CocoImage> coco_images;
    std::map<int, std::vector<CocoAnnotation>> coco_annotations;
    for (int i = 0; i < n; ++i) {
      ViewResult& r = scene.results[i];
      ann.camera[i] = r.camera;
      ann.gt[i] = r.poses;
      ann.gt_info[i] = r.infos;
      ann.gt_ellipse[i] = r.ellipses;
      CocoImage im;
      im.file_name = RgbPath(SceneDir("", config.split, s), i).generic_string();
      im.width = config.width;
      im.height = config.height;
      im.im_id = i;
      coco_images.push_back(im);
      coco_annotations[i] = std::move(r.coco);
      summary.annotations += static_cast<int>(r.poses.size());
    }
    {
      const std::lock_guard<std::mutex> lock(writer_mutex);
      writer.AddScene(s, ann, std::move(coco_images), std::move(coco_annotations));
    }
    summary.images += n;
    ++summary.scenes;
  };
  tbb::parallel_pipeline(
      static_cast<size_t>(2 * threads),
      tbb::make_filter<void, std::shared_ptr<FrameJob>>(tbb::filter_mode::serial_in_order, render) &
          tbb::make_filter<std::shared_ptr<FrameJob>, std::shared_ptr<FrameJob>>(
              tbb::filter_mode::parallel, write) &
          tbb::make_filter<std::shared_ptr<FrameJob>, void>(tbb::filter_mode::serial_in_order,
                                                            add));
  progress.Finish();

  WriteModels(writer, models);
  // The dataset's camera: every view's K (ConfigIntrinsics) and depth scale.
  writer.SetCamera(
      CameraInfoFromK(ConfigIntrinsics(config), config.width, config.height, kDefaultDepthScale));
  std::vector<CocoCategory> categories;
  for (size_t k = 0; k < models.models.size(); ++k)
    categories.push_back(
        {static_cast<int>(k) + 1, ModelName(*models.models[k]), ModelCategory(*models.models[k])});
  Json info = {{"description", "occbench dataset " + config.name},
               {"occbench_version", OCCBENCH_VERSION_STRING},
               {"ellipse_convention",
                "[cx, cy, a, b, theta] in occbench pixel-centre coordinates (pixel "
                "(u, v) at integer u, v); add 0.5 to cx, cy for COCO's pixel-edge "
                "coordinates"}};
  writer.SetCocoHeader(categories, info);
  DatasetInfo dinfo;
  dinfo.config = Json::parse(ToJson(config).dump());
  dinfo.seed = config.seed;
  dinfo.occbench_version = OCCBENCH_VERSION_STRING;
  writer.SetDatasetInfo(dinfo);
  summary.dataset_hash = writer.Finish();
  if (options.shard) {
    // The completion marker, last: what the shard is.
    ShardRecord record;
    record.shard = *options.shard;
    record.seed = config.seed;
    record.occbench_version = OCCBENCH_VERSION_STRING;
    record.config = dinfo.config;
    record.split = config.split;
    record.scenes = scene_ids;
    record.manifest_sha256 = summary.dataset_hash;
    writer.WriteUnlisted(kShardRecordName, EncodeShardRecord(record));
  }
  writer.Commit();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace occ
