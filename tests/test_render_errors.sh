#!/usr/bin/env bash
# test_render_errors.sh - dcrender refuses bad input: each case must exit
# non-zero, print its specific message, and leave no output file (nor a
# temporary one) behind.
#
#   test_render_errors.sh RESULTS_DIR DCRENDER TMPDIR PLUGIN_DIR
set -u
results=$1 tmp=$3
dcrender=$(cd "$(dirname "$2")" && pwd)/$(basename "$2") # absolute: some cases run elsewhere
plugins=$(cd "$4" && pwd)  # absolute: scene-relative paths would not find it
suite=${SUITE:-render-errors}
mkdir -p "$results" "$tmp"
passed=0 failed=0

# A scene that renders; cases below break one thing in it.
good='{"camera": {"position": [0, 0, -5], "look_at": [0, 0, 0], "fov": 40},
 "film": {"width": 8, "height": 6},
 "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 2}],
 "surfaces": [{"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0]}],
 "volumes": [{"shader": "homogeneous", "params": {"sigma_s": 1}}]}'

# expect NAME EXPECTED_EXIT MESSAGE_SUBSTRING SCENE_TEXT [EXTRA_ARGS...]
# SCENE_TEXT "-" means: use the scene path given in EXTRA_ARGS' place.
expect() {
    local name=$1 want_rc=$2 message=$3 text=$4; shift 4
    local dir="$tmp/$name"
    rm -rf "$dir"; mkdir -p "$dir"
    printf '%s' "$text" > "$dir/scene.json"
    local rc=0
    "$dcrender" "$dir/scene.json" -o "$dir/out.exr" --png "$dir/out.png" "$@" \
        > /dev/null 2> "$dir/stderr" || rc=$?
    local why=""
    if [ "$rc" -eq 0 ]; then why="exit status 0"
    elif [ "$want_rc" != any ] && [ "$rc" -ne "$want_rc" ]; then why="exit status $rc, want $want_rc"
    elif ! grep -qF -- "$message" "$dir/stderr"; then why="message lacks '$message'"
    elif [ -n "$(find "$dir" -name '*.exr*' -o -name '*.png*' -o -name '.out.*')" ]; then
        why="left output: $(find "$dir" -name '*.exr*' -o -name '*.png*' -o -name '.out.*' | tr '\n' ' ')"
    fi
    if [ -z "$why" ]; then
        passed=$((passed + 1)); echo "[       OK ] $name: $(head -c 200 "$dir/stderr")"
    else
        failed=$((failed + 1)); echo "[  FAILED  ] $name: $why; stderr: $(cat "$dir/stderr")"
    fi
}

# The good scene itself renders (so the cases below fail for their own reason).
expect_ok() {
    local dir="$tmp/good"; rm -rf "$dir"; mkdir -p "$dir"
    printf '%s' "$good" > "$dir/scene.json"
    if "$dcrender" "$dir/scene.json" -o "$dir/out.exr" -q && [ -s "$dir/out.exr" ]; then
        passed=$((passed + 1)); echo "[       OK ] good scene renders"
    else
        failed=$((failed + 1)); echo "[  FAILED  ] good scene does not render"
    fi
}
expect_ok

sub() { printf '%s' "$good" | sed -e "$1"; }

expect syntax_error 1 "scene.json:2:" "$(sub 's/"width": 8,/"width": 8/')"
expect unknown_top_key 1 "unknown key 'lightz'" "$(sub 's/"lights"/"lightz"/')"
expect unknown_camera_key 1 "camera: unknown key 'fvo'" "$(sub 's/"fov"/"fvo"/')"
expect wrong_type 1 "film.width: expected an integer, got a string" "$(sub 's/"width": 8/"width": "8"/')"
expect fractional_int 1 "film.height: expected an integer, got a fractional number" "$(sub 's/"height": 6/"height": 6.5/')"
expect split_range 1 "integrator.indirect_samples: 17 is out of range" "$(sub 's/"height": 6}/"height": 6}, "integrator": {"indirect_samples": 17}/')"
expect shutter_reversed 1 "camera.shutter: opens at 1, after it closes at 0" "$(sub 's/"fov": 40/"fov": 40, "shutter": [1, 0]/')"
expect shutter_shape 1 "camera.shutter: expected an array of 2 numbers" "$(sub 's/"fov": 40/"fov": 40, "shutter": 1/')"
expect light_group 1 "lights[0].group: 8 is out of range" "$(sub 's/"intensity": 2/"intensity": 2, "group": 8/')"
expect aovs_type 1 "film.aovs: expected true or false" "$(sub 's/"height": 6/"height": 6, "aovs": 1/')"
expect motion_and_transform 1 "give 'transform' or 'motion', not both" "$(sub 's/"params": {"sigma_s": 1}/"params": {"sigma_s": 1}, "transform": {"scale": 2}, "motion": {"times": [0, 1], "transforms": [{}, {}]}/')"
expect motion_times 1 "volumes[0].motion.times[1]: 0 does not follow 0" "$(sub 's/"params": {"sigma_s": 1}/"params": {"sigma_s": 1}, "motion": {"times": [0, 0], "transforms": [{}, {}]}/')"
expect motion_lengths 1 "must be arrays of the same length" "$(sub 's/"params": {"sigma_s": 1}/"params": {"sigma_s": 1}, "motion": {"times": [0, 1, 2], "transforms": [{}, {}]}/')"
expect fov_range 1 "camera.fov: 180 is out of range" "$(sub 's/"fov": 40/"fov": 180/')"
expect overflow 1 "scene.json:1:" "$(sub 's/"fov": 40/"fov": 1e999/')"
expect nan_literal 1 "JSON syntax error" "$(sub 's/"fov": 40/"fov": NaN/')"
expect negative_intensity 1 "lights[0].intensity: -2 is out of range" "$(sub 's/"intensity": 2/"intensity": -2/')"
expect missing_key 1 "missing required key 'position'" "$(sub 's/"position": \[0, 0, -5\], //')"
expect bad_light_type 1 'lights[0].type: unknown value "pointy"' "$(sub 's/"type": "point"/"type": "pointy"/')"
expect duplicate_key 1 "duplicate object key" "$(sub 's/"width": 8,/"width": 8, "width": 9,/')"
expect zero_normal 1 "surfaces[0]: 'normal' has zero length" "$(sub 's/"normal": \[0, 1, 0\]/"normal": [0, 0, 0]/')"
expect unknown_shader 1 "nosuchshader" "$(sub 's/"homogeneous"/"nosuchshader"/')"
expect unknown_param 1 "shader 'homogeneous' has no parameter 'sigma_x'" "$(sub 's/"sigma_s": 1/"sigma_x": 1/')"
expect param_type 1 "volumes[0].params.sigma_s: expected an array of 3 numbers (or one number), got a string" "$(sub 's/"sigma_s": 1/"sigma_s": "red"/')"
expect param_range 1 "sigma_s" "$(sub 's/"sigma_s": 1/"sigma_s": -1/')"
expect missing_plugin 1 "no/such/plugin.so" "$(sub 's/"shader": "homogeneous"/"plugin": "no\/such\/plugin.so", "shader": "x"/')"
expect noise_param_type 1 "parameter 'octaves' is an int" "$(sub "s|\"shader\": \"homogeneous\", \"params\": {\"sigma_s\": 1}|\"plugin\": \"$plugins/noise.so\", \"params\": {\"octaves\": 2.5}|")"
expect bad_crop 2 "crop window [0, 0, 9, 6]" "$good" --crop 0,0,9,6
expect bad_threads 2 "--threads: '0' is not an integer" "$good" -t 0
expect bad_option 2 "unknown option '--bogus'" "$good" --bogus
expect missing_output_dir 1 "cannot write" "$good" -o "$tmp/no/such/dir/out.exr"
expect bad_film_crop 1 "film.crop: crop window [2, 2, 2, 4]" "$(sub 's/"height": 6}/"height": 6, "crop": [2, 2, 2, 4]}/')"
expect bad_exposure 2 "--exposure: 'bright' is not a number" "$good" --exposure bright
expect missing_ocio 1 "cannot read OpenColorIO config '$tmp/none.ocio'" "$good" --ocio "$tmp/none.ocio"
printf 'not: [an, ocio, config\n' > "$tmp/broken.ocio"
expect broken_ocio 1 "OpenColorIO config '$tmp/broken.ocio'" "$good" --ocio "$tmp/broken.ocio"
expect option_without_value 2 "option '-o' needs a value" "$good" -o

# A missing scene file names the path.
dir="$tmp/missing_scene"; rm -rf "$dir"; mkdir -p "$dir"
rc=0; "$dcrender" "$dir/absent.json" -o "$dir/out.exr" 2> "$dir/stderr" || rc=$?
if [ "$rc" -ne 0 ] && grep -qF "cannot open scene file '$dir/absent.json'" "$dir/stderr" \
   && [ ! -e "$dir/out.exr" ]; then
    passed=$((passed + 1)); echo "[       OK ] missing_scene: $(cat "$dir/stderr")"
else
    failed=$((failed + 1)); echo "[  FAILED  ] missing_scene: rc $rc, $(cat "$dir/stderr")"
fi

# Without -o there is nothing to write: refused before any work.
dir="$tmp/no_output"; rm -rf "$dir"; mkdir -p "$dir"
printf '%s' "$good" > "$dir/scene.json"
rc=0; "$dcrender" "$dir/scene.json" 2> "$dir/stderr" || rc=$?
if [ "$rc" -eq 2 ] && grep -qF -- "-o OUT.exr is required" "$dir/stderr"; then
    passed=$((passed + 1)); echo "[       OK ] no_output: $(cat "$dir/stderr")"
else
    failed=$((failed + 1)); echo "[  FAILED  ] no_output: rc $rc, $(cat "$dir/stderr")"
fi

# An existing output is left untouched when a render fails.
dir="$tmp/keep_old"; rm -rf "$dir"; mkdir -p "$dir"
printf 'old' > "$dir/out.exr"
printf '%s' "$(sub 's/"fov": 40/"fov": -1/')" > "$dir/scene.json"
rc=0; "$dcrender" "$dir/scene.json" -o "$dir/out.exr" 2> "$dir/stderr" || rc=$?
if [ "$rc" -ne 0 ] && [ "$(cat "$dir/out.exr")" = old ] && [ "$(ls -A "$dir" | wc -l)" -eq 3 ]; then
    passed=$((passed + 1)); echo "[       OK ] keep_old: a failed render leaves the old image"
else
    failed=$((failed + 1)); echo "[  FAILED  ] keep_old: rc $rc, files: $(ls -A "$dir")"
fi

ok()  { passed=$((passed + 1)); echo "[       OK ] $1"; }
bad() { failed=$((failed + 1)); echo "[  FAILED  ] $1"; }
fresh() { rm -rf "$1"; mkdir -p "$1"; }
# wait_gone PID SECONDS: 0 if the process ended within SECONDS.
wait_gone() {
    local i
    for ((i = 0; i < $2 * 20; ++i)); do kill -0 "$1" 2> /dev/null || return 0; sleep 0.05; done
    return 1
}
# expect_interrupted NAME DIR PID SECONDS: the interrupted dcrender PID
# ends within SECONDS, exits 130 and leaves nothing in DIR but its scene and
# stderr.
expect_interrupted() {
    local rc=0
    if ! wait_gone "$3" "$4"; then
        kill -KILL "$3"; wait "$3" 2> /dev/null
        bad "$1: still running $4 s after the interrupt"
        return
    fi
    wait "$3" || rc=$?
    if [ "$rc" -eq 130 ] && [ "$(ls -A "$2" | sort | tr '\n' ' ')" = "scene.json stderr " ]; then
        ok "$1: $(tr '\n' ' ' < "$2/stderr")"
    else bad "$1: rc $rc, files: $(ls -A "$2")"; fi
}

# An interrupted render (SIGTERM, SIGINT) writes nothing and exits 130.
for sig in TERM INT; do
    dir="$tmp/interrupted_$sig"; fresh "$dir"
    printf '%s' "$good" > "$dir/scene.json"
    "$dcrender" "$dir/scene.json" -o "$dir/out.exr" --png "$dir/out.png" --spp 1000000 \
        2> "$dir/stderr" &
    pid=$!
    sleep 0.5
    kill -s "$sig" "$pid"
    expect_interrupted "interrupted_$sig" "$dir" "$pid" 10
done

# Numbers and what is derived from them: overflow and underflow are refused
# at load, naming the file, the key and the value.
expect inf_point_light 1 "lights[0]: 'color' [2, 2, 2] times 'intensity' 3e+38 overflows" \
    "$(sub 's/"intensity": 2}/"intensity": 3e38, "color": 2}/')"
expect tiny_sphere_light 1 "lights[0]: 'radius' 1e-30 is too small: its square 0 underflows" \
    "$(sub 's/{"type": "point", "position": \[0, 3, 0\], "intensity": 2}/{"type": "sphere", "position": [0, 3, 0], "radius": 1e-30, "power": 1}/')"
expect huge_sphere_power 1 "gives a radiance that overflows" \
    "$(sub 's/{"type": "point", "position": \[0, 3, 0\], "intensity": 2}/{"type": "sphere", "position": [0, 3, 0], "radius": 1e-15, "power": 3e38}/')"
expect double_underflow 1 "scene.json:3:67: lights[0].intensity: 1e-400 underflows to 0" \
    "$(sub 's/"intensity": 2}/"intensity": 1e-400}/')"
expect float_underflow 1 "lights[0].intensity: 1e-50 underflows single precision to 0" \
    "$(sub 's/"intensity": 2}/"intensity": 1e-50}/')"
expect param_underflow 1 "volumes[0].params.sigma_s[1]: 1e-999 underflows to 0" \
    "$(sub 's/"sigma_s": 1/"sigma_s": [1, 1e-999, 1]/')"
expect camera_overflow 1 "camera: 'look_at' - 'position' = [inf, 0, 0] overflows single precision" \
    "$(sub 's/"position": \[0, 0, -5\], "look_at": \[0, 0, 0\]/"position": [-3e38, 0, 0], "look_at": [3e38, 0, 0]/')"
expect tiny_up_is_fine 1 "camera.fov: 180 is out of range" \
    "$(sub 's/"fov": 40/"fov": 180, "up": [0, 1e-30, 0]/')"

# A shader found nowhere: the message lists the folders searched.
expect missing_shader_folders 1 "folders searched for nosuchshader.so: '$tmp/plugins-a', '$tmp/plugins-b' (plugin path)" \
    "$(sub 's/"homogeneous"/"nosuchshader"/')" --plugin-path "$tmp/plugins-a:$tmp/plugins-b"

# --no-scene-plugins: no file named by the scene is loaded; names on the
# plugin path still are.
expect no_scene_plugins_path 1 "'plugin' names the file '$plugins/noise.so', and --no-scene-plugins" \
    "$(sub "s|\"shader\": \"homogeneous\", \"params\": {\"sigma_s\": 1}|\"plugin\": \"$plugins/noise.so\"|")" --no-scene-plugins
expect no_scene_plugins_shader 1 "'shader' 'noise.so' names a file, and --no-scene-plugins" \
    "$(sub 's|"shader": "homogeneous", "params": {"sigma_s": 1}|"shader": "noise.so"|')" --no-scene-plugins
dir="$tmp/no_scene_plugins_by_name"; fresh "$dir"
sub 's|"shader": "homogeneous", "params": {"sigma_s": 1}|"plugin": "noise"|' > "$dir/scene.json"
if "$dcrender" "$dir/scene.json" -o "$dir/out.exr" -q --no-scene-plugins --plugin-path "$plugins" \
       2> "$dir/stderr" && [ -s "$dir/out.exr" ]; then
    ok "no_scene_plugins_by_name: a plugin found by name on --plugin-path still loads"
else bad "no_scene_plugins_by_name: $(cat "$dir/stderr")"; fi

# Outputs that are the input, or each other, are refused before rendering
# (device and inode, not the spelling), and the scene is left as it was.
# refuse_output NAME MESSAGE ARGS...: run in the case's folder with the good
# scene as scene.json.
refuse_output() {
    local name=$1 message=$2; shift 2
    local dir="$tmp/$name"; fresh "$dir"
    printf '%s' "$good" > "$dir/scene.json"
    [ -n "${setup:-}" ] && (cd "$dir" && eval "$setup")
    local rc=0
    (cd "$dir" && "$dcrender" "$@" -q > /dev/null 2> stderr) || rc=$?
    if [ "$rc" -ne 2 ]; then bad "$name: exit status $rc, want 2; stderr: $(cat "$dir/stderr")"
    elif ! grep -qF -- "$message" "$dir/stderr"; then bad "$name: message lacks '$message': $(cat "$dir/stderr")"
    elif [ "$(cat "$dir/scene.json")" != "$good" ]; then bad "$name: the scene file was changed"
    elif [ -n "$(find "$dir" -name '.*.XXXXXX' -o -name '.*.exr.*' -o -name '.*.png.*')" ]; then bad "$name: temporary files left"
    else ok "$name: $(cat "$dir/stderr")"; fi
}
refuse_output out_is_scene "-o 'scene.json' is the scene file 'scene.json'" scene.json -o scene.json
refuse_output png_is_scene "--png 'scene.json' is the scene file 'scene.json'" scene.json -o out.exr --png scene.json
refuse_output png_is_scene_spelt_otherwise "--png './../out_is_scene/../png_is_scene_spelt_otherwise/scene.json' is the scene file" \
    scene.json -o out.exr --png ./../out_is_scene/../png_is_scene_spelt_otherwise/scene.json
refuse_output outputs_alike "--png './a.exr' and -o 'a.exr' name the same file" scene.json -o a.exr --png ./a.exr
setup='printf x > a.exr; mkdir sub' refuse_output outputs_alike_existing "--png 'sub/../a.exr' and -o 'a.exr' name the same file" \
    scene.json -o a.exr --png sub/../a.exr
setup='ln -s scene.json link.exr' refuse_output output_links_to_scene "-o 'link.exr' is the scene file" scene.json -o link.exr
setup='ln scene.json hard.exr' refuse_output output_hard_link_to_scene "-o 'hard.exr' is the scene file" scene.json -o hard.exr
# Special files at an output path are never replaced.
setup='mkfifo out.exr' refuse_output output_fifo "-o 'out.exr' exists and is a FIFO: refusing to replace it" scene.json -o out.exr
setup='mkfifo p.png' refuse_output png_fifo "--png 'p.png' exists and is a FIFO" scene.json -o out.exr --png p.png
setup='mkdir d.exr' refuse_output output_directory "-o 'd.exr' exists and is a directory" scene.json -o d.exr
for f in output_fifo png_fifo; do
    p=$tmp/$f/out.exr; [ $f = png_fifo ] && p=$tmp/$f/p.png
    [ -p "$p" ] && ok "$f: the FIFO is still there" || bad "$f: the FIFO at $p was replaced"
done

# A FIFO as the scene is refused at once rather than read forever.
dir="$tmp/scene_fifo"; fresh "$dir"; mkfifo "$dir/scene.json"
rc=0; timeout 10 "$dcrender" "$dir/scene.json" -o "$dir/out.exr" 2> "$dir/stderr" || rc=$?
if [ "$rc" -eq 1 ] && grep -qF "scene file '$dir/scene.json' is not a regular file" "$dir/stderr"; then
    ok "scene_fifo: $(cat "$dir/stderr")"
else bad "scene_fifo: rc $rc, $(cat "$dir/stderr")"; fi

# A sample that comes back Inf (a point light just above the floor) is
# counted and clamped; the image is written and the count reported.
dir="$tmp/nonfinite_samples"; fresh "$dir"
sub 's/"position": \[0, 3, 0\], "intensity": 2}/"position": [0, -0.9999, 0], "intensity": 3e38}/' > "$dir/scene.json"
rc=0; "$dcrender" "$dir/scene.json" -o "$dir/out.exr" 2> "$dir/stderr" || rc=$?
if [ "$rc" -eq 0 ] && grep -qE "dcrender: warning: [1-9][0-9]* of 48 camera-ray samples were NaN or Inf and were counted as 0" "$dir/stderr" \
   && grep -qE ", [1-9][0-9]* non-finite samples, 0 capped walks$" "$dir/stderr"; then
    ok "nonfinite_samples: $(tail -1 "$dir/stderr")"
else bad "nonfinite_samples: rc $rc, $(cat "$dir/stderr")"; fi

# A majorant of 1e30 (a noise volume that dense) would keep the reference
# estimator's tracking walks going for ~1e30 collisions: the library's work
# caps stop them, and dcrender reports how many, once.
dir="$tmp/capped_walks"; fresh "$dir"
sub 's/"height": 6},/"height": 6}, "integrator": {"estimator": "reference"},/; s/{"shader": "homogeneous", "params": {"sigma_s": 1}}/{"shader": "noise", "params": {"density": 1e30}}/' \
    > "$dir/scene.json"
rc=0; timeout 60 "$dcrender" "$dir/scene.json" -o "$dir/out.exr" --plugin-path "$plugins" -t 1 2> "$dir/stderr" || rc=$?
if [ "$rc" -eq 0 ] && [ -s "$dir/out.exr" ] \
   && grep -qE ", [1-9][0-9]* capped walks$" "$dir/stderr" \
   && [ "$(grep -c "walks stopped at the library's work caps" "$dir/stderr")" -eq 1 ]; then
    ok "capped_walks: $(tail -2 "$dir/stderr" | tr '\n' ' ')"
else bad "capped_walks: rc $rc, $(cat "$dir/stderr")"; fi

# SIGINT stops inside a pixel: a 1x1 film at 2^20 samples (minutes of work)
# exits 130 soon after it, with nothing written.
dir="$tmp/interrupt_one_pixel"; fresh "$dir"
sub 's/"width": 8, "height": 6}/"width": 1, "height": 1, "samples": 1048576}, "integrator": {"light_samples": 64}/' > "$dir/scene.json"
"$dcrender" "$dir/scene.json" -o "$dir/out.exr" --png "$dir/out.png" -t 1 2> "$dir/stderr" &
pid=$!
sleep 0.5
kill -INT "$pid"
expect_interrupted interrupt_one_pixel "$dir" "$pid" 5

# A second SIGINT ends the process at once, even while one camera ray takes
# far longer than that (4096 light samples through a finely stepped medium).
dir="$tmp/interrupt_twice"; fresh "$dir"
printf '%s' '{"camera": {"position": [0, 0, -5], "look_at": [0, 0, 0], "fov": 1},
 "film": {"width": 1, "height": 1},
 "integrator": {"light_samples": 4096, "step_rate": 100, "shadow_step_rate": 100},
 "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 2}],
 "volumes": [{"shader": "noise", "params": {"octaves": 12, "frequency": 50, "density": 1}}]}' \
    > "$dir/scene.json"
"$dcrender" "$dir/scene.json" -o "$dir/out.exr" --png "$dir/out.png" -t 1 2> "$dir/stderr" &
pid=$!
sleep 0.5
kill -INT "$pid" 2> /dev/null
sleep 0.3
kill -INT "$pid" 2> /dev/null
expect_interrupted interrupt_twice "$dir" "$pid" 2

echo "$suite $passed $failed 0" > "$results/$suite.result"
echo "$suite: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
