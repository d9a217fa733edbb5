# Renders views of an occbench dataset with Blender Cycles (issue 17, point 5); run by
# perf/blender_compare.sh:
#
#   blender -b --factory-startup -P perf/blender_render.py -- --data DIR [--scene S] [--views N]
#       [--threads T] [--out DIR] [--validate-view V] [--no-persistent-data]
#
# Cycles at 1 sample, no bounces, no denoising, the object-index pass on (pass_index = the GT's
# index in scene_gt.json + 1, the index of its mask files), the box pixel filter at its smallest
# width (0.01 px: each pixel's one sample at its centre, as occbench's labels are).
# Every view is rendered twice: without file output (compositor off, write_still off) and with it
# (the RGB image as PNG and the object-index pass as a 32-bit RGB EXR through a compositor File Output
# node). Prints per-view seconds (wall, and the process's CPU time: all its threads) and the
# medians, and for --validate-view the IoU of the
# object-index pass against occbench's mask_visib/ of every GT of that view.
#
# Conventions. scene_gt.json's cam_R_m2c, cam_t_m2c and scene_camera.json's cam_R_w2c, cam_t_w2c
# are BOP's: x_cam = R x + t in mm, the OpenCV camera (x right, y down, looking down +z). A
# Blender camera looks down its -z with +y up, so its local frame is the OpenCV one times
# diag(1, -1, -1): camera matrix_world = inv(T_w2c) diag(1, -1, -1, 1); object matrix_world =
# inv(T_w2c) T_m2c (world frame, mm as Blender units). cam_K: OpenCV pixel centres at integer
# coordinates, Blender's at half-integers, so the principal point sits at (cx + 0.5, cy + 0.5) in
# Blender's continuous pixel frame; with the sensor fitted to the width (or to the height when the
# image is taller than wide), lens = fx * sensor / W, shift_x = (W / 2 - cx - 0.5) / W,
# shift_y = (cy + 0.5 - H / 2) a / W (fractions of the fitted size), a = fx / fy the pixel
# aspect (1 in occbench's datasets; the non-square case follows the same derivation, untested).

import argparse
import array
import json
import math
import os
import statistics
import sys
import time

import bpy
from mathutils import Matrix


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_render.py")
    p.add_argument("--data", required=True)
    p.add_argument("--scene", type=int, default=0)
    p.add_argument("--views", type=int, default=20)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="/tmp/occbench-blender")
    p.add_argument("--validate-view", type=int, default=0)
    p.add_argument("--no-persistent-data", action="store_true")
    return p.parse_args(argv)


def load_json(path):
    with open(path) as f:
        return json.load(f)


def find_split(data):
    ds = load_json(os.path.join(data, "dataset.json"))
    split = ds.get("config", {}).get("split", "test")
    return split


def pose(r, t):
    return Matrix(((r[0], r[1], r[2], t[0]), (r[3], r[4], r[5], t[1]),
                   (r[6], r[7], r[8], t[2]), (0.0, 0.0, 0.0, 1.0)))


CV_TO_BLENDER_CAM = Matrix(((1, 0, 0, 0), (0, -1, 0, 0), (0, 0, -1, 0), (0, 0, 0, 1)))


def import_models(models_dir, obj_ids):
    meshes = {}
    for oid in sorted(obj_ids):
        path = os.path.join(models_dir, "obj_%06d.ply" % oid)
        before = set(bpy.data.objects)
        bpy.ops.import_mesh.ply(filepath=path)
        new = [o for o in bpy.data.objects if o not in before]
        if len(new) != 1:
            raise SystemExit("blender_render.py: %s: expected one object, got %d" % (path, len(new)))
        mesh = new[0].data
        bpy.data.objects.remove(new[0], do_unlink=True)
        mat = bpy.data.materials.new("obj_%06d" % oid)
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes.get("Principled BSDF")
        if bsdf is not None:
            g = 0.3 + 0.05 * (oid % 10)
            bsdf.inputs["Base Color"].default_value = (g, 0.6 * g + 0.2, 0.5, 1.0)
        mesh.materials.clear()
        mesh.materials.append(mat)
        meshes[oid] = mesh
    return meshes


def setup_scene(args, width, height):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = 1
    cy.preview_samples = 1
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    for b in ("max_bounces", "diffuse_bounces", "glossy_bounces", "transmission_bounces",
              "volume_bounces", "transparent_max_bounces"):
        setattr(cy, b, 0)
    cy.caustics_reflective = False
    cy.caustics_refractive = False
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 0.01
    cy.seed = 0
    scene.render.threads_mode = "FIXED"
    scene.render.threads = args.threads
    scene.render.use_persistent_data = not args.no_persistent_data
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.compression = 15
    scene.render.use_compositing = True
    scene.render.use_sequencer = False
    scene.view_layers[0].use_pass_object_index = True
    world = bpy.data.worlds.new("world")
    world.color = (0.45, 0.5, 0.55)
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    if bg is not None:
        bg.inputs["Color"].default_value = (0.45, 0.5, 0.55, 1.0)
        bg.inputs["Strength"].default_value = 0.3
    scene.world = world
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), 0.0, math.radians(30))
    scene.collection.objects.link(sun)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.clip_start = 1.0
    cam.data.clip_end = 1.0e6
    scene.collection.objects.link(cam)
    scene.camera = cam
    # Compositor: the object-index pass to a 32-bit single-channel EXR per view.
    scene.use_nodes = True
    tree = scene.node_tree
    for n in list(tree.nodes):
        tree.nodes.remove(n)
    rl = tree.nodes.new("CompositorNodeRLayers")
    comp = tree.nodes.new("CompositorNodeComposite")
    tree.links.new(rl.outputs["Image"], comp.inputs["Image"])
    fo = tree.nodes.new("CompositorNodeOutputFile")
    fo.base_path = os.path.join(args.out, "index")
    fo.format.file_format = "OPEN_EXR"
    fo.format.color_depth = "32"
    fo.format.color_mode = "RGB"
    fo.format.exr_codec = "ZIP"
    fo.file_slots[0].path = "index_"
    tree.links.new(rl.outputs["IndexOB"], fo.inputs[0])
    return scene, cam


def set_camera(scene, cam, k, width, height, r_w2c, t_w2c):
    fx, cx, fy, cyy = k[0], k[2], k[4], k[5]
    # A Blender pixel is pixel_aspect_y / pixel_aspect_x times as tall as wide: with the sensor
    # fitted to the width, the focal length in rows is fx / a, so a = fx / fy.
    a = fx / fy
    scene.render.pixel_aspect_x = 1.0 / a if a < 1.0 else 1.0
    scene.render.pixel_aspect_y = a if a > 1.0 else 1.0
    data = cam.data
    data.type = "PERSP"
    data.sensor_width = 36.0
    if width >= height / a:
        data.sensor_fit = "HORIZONTAL"
        fit_px = width  # the fitted size in column widths
    else:
        data.sensor_fit = "VERTICAL"
        data.sensor_height = 36.0
        fit_px = height * a
    data.lens = fx * 36.0 / fit_px
    data.shift_x = (width / 2.0 - cx - 0.5) / fit_px
    data.shift_y = (cyy + 0.5 - height / 2.0) * a / fit_px
    cam.matrix_world = pose(r_w2c, t_w2c).inverted() @ CV_TO_BLENDER_CAM


def read_pixels(path, width, height):
    img = bpy.data.images.load(path, check_existing=False)
    img.colorspace_settings.name = "Non-Color"
    if tuple(img.size) != (width, height):
        raise SystemExit("blender_render.py: %s is %dx%d, expected %dx%d" %
                         (path, img.size[0], img.size[1], width, height))
    buf = array.array("f", [0.0]) * (width * height * img.channels)
    img.pixels.foreach_get(buf)
    ch = img.channels
    bpy.data.images.remove(img)
    # first channel, rows top to bottom (Blender stores bottom to top)
    out = []
    for y in range(height - 1, -1, -1):
        row = buf[(y * width) * ch:(y * width + width) * ch:ch]
        out.append(row)
    return out


def main():
    args = parse_args()
    data = args.data
    split = find_split(data)
    cam_info = load_json(os.path.join(data, "camera.json"))
    width, height = int(cam_info["width"]), int(cam_info["height"])
    scene_dir = os.path.join(data, split, "%06d" % args.scene)
    gt = load_json(os.path.join(scene_dir, "scene_gt.json"))
    cams = load_json(os.path.join(scene_dir, "scene_camera.json"))
    views = sorted(gt.keys(), key=int)[:args.views]
    obj_ids = {g["obj_id"] for v in views for g in gt[v]}
    scene, cam = setup_scene(args, width, height)
    meshes = import_models(os.path.join(data, "models"), obj_ids)
    objects = {}  # (gt index, obj_id) -> object

    def place(view):
        c = cams[view]
        set_camera(scene, cam, c["cam_K"], width, height, c["cam_R_w2c"], c["cam_t_w2c"])
        w2c_inv = pose(c["cam_R_w2c"], c["cam_t_w2c"]).inverted()
        used = set()
        for i, g in enumerate(gt[view]):
            key = (i, g["obj_id"])
            o = objects.get(key)
            if o is None:
                o = bpy.data.objects.new("gt_%d_obj_%d" % key, meshes[g["obj_id"]])
                o.pass_index = i + 1
                scene.collection.objects.link(o)
                objects[key] = o
            m = w2c_inv @ pose(g["cam_R_m2c"], g["cam_t_m2c"])
            if o.matrix_world != m:
                o.matrix_world = m
            o.hide_render = False
            used.add(key)
        for key, o in objects.items():
            if key not in used and not o.hide_render:
                o.hide_render = True

    os.makedirs(args.out, exist_ok=True)
    bare, with_files, bare_cpu, files_cpu = [], [], [], []
    validate = str(args.validate_view)
    for n, view in enumerate(views):
        place(view)
        scene.frame_current = int(view) + 1
        scene.use_nodes = False
        t0, c0 = time.perf_counter(), time.process_time()
        bpy.ops.render.render(write_still=False)
        t1, c1 = time.perf_counter(), time.process_time()
        scene.use_nodes = True
        scene.render.filepath = os.path.join(args.out, "rgb", "%06d.png" % int(view))
        t2, c2 = time.perf_counter(), time.process_time()
        bpy.ops.render.render(write_still=True)
        t3, c3 = time.perf_counter(), time.process_time()
        bare.append(t1 - t0)
        with_files.append(t3 - t2)
        bare_cpu.append(c1 - c0)
        files_cpu.append(c3 - c2)
        print("view %s: cycles %.4f s (CPU %.4f s), with file output %.4f s (CPU %.4f s)" %
              (view, t1 - t0, c1 - c0, t3 - t2, c3 - c2), flush=True)

    print("cycles_views: %d" % len(views))
    print("cycles_first_view_s: %.4f" % bare[0])
    print("cycles_median_s: %.4f" % statistics.median(bare))
    print("cycles_with_files_median_s: %.4f" % statistics.median(with_files))
    print("cycles_cpu_median_s: %.4f" % statistics.median(bare_cpu))
    print("cycles_with_files_cpu_median_s: %.4f" % statistics.median(files_cpu))
    if len(bare) > 1:
        print("cycles_median_after_first_s: %.4f" % statistics.median(bare[1:]))

    if validate in gt and validate in [v for v in views]:
        idx = read_pixels(os.path.join(args.out, "index", "index_%04d.exr" % (int(validate) + 1)),
                          width, height)
        worst = 1.0
        for i, g in enumerate(gt[validate]):
            mpath = os.path.join(scene_dir, "mask_visib", "%06d_%06d.png" % (int(validate), i))
            mask = read_pixels(mpath, width, height)
            inter = union = ours = theirs = 0
            for y in range(height):
                mr, ir = mask[y], idx[y]
                for x in range(width):
                    a = mr[x] > 0.5
                    b = int(round(ir[x])) == i + 1
                    if a or b:
                        union += 1
                        if a and b:
                            inter += 1
                        if a:
                            ours += 1
                        if b:
                            theirs += 1
            if ours == 0 and theirs == 0:
                print("iou view %s gt %d obj %d: no visible pixel in either" % (validate, i,
                                                                               g["obj_id"]))
                continue
            iou = inter / union
            worst = min(worst, iou) if ours > 0 else worst
            print("iou view %s gt %d obj %d: %.4f (occbench %d px, cycles %d px, both %d)" %
                  (validate, i, g["obj_id"], iou, ours, theirs, inter))
        print("iou_min_visible: %.4f" % worst)
    else:
        print("blender_render.py: --validate-view %s is not among the rendered views" % validate)


main()
