/*
 * output.c - output paths checked by what they are, images written all or
 * nothing (see output.h).
 */
#include <errno.h>    /* errno */
#include <pthread.h>  /* pthread_sigmask */
#include <signal.h>   /* sigset_t, sig_atomic_t */
#include <stdio.h>    /* snprintf, rename */
#include <stdlib.h>   /* mkstemp */
#include <string.h>   /* strrchr, strcmp, strerror, memset */
#include <sys/stat.h> /* stat, fchmod, umask */
#include <unistd.h>   /* access, close, unlink */

#include "output.h"

/*==== Temporary files =====================================================*/

/* The temporaries that exist right now, so that a signal handler can remove
 * them before it ends the process. Changed only with SIGINT and SIGTERM
 * blocked, so the handler never sees a half-written name. */
enum { TEMP_EXR = 0, TEMP_PNG = 1, TEMP_SLOTS = 2 };
static char temp_path[TEMP_SLOTS][4096];
static volatile sig_atomic_t temp_live[TEMP_SLOTS];

void output_discard_temporaries(void)
{
    for (int i = 0; i < TEMP_SLOTS; ++i)
        if (temp_live[i]) {
            temp_live[i] = 0;
            unlink(temp_path[i]);
        }
}

static void block_signals(sigset_t *old)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, old);
}

static void restore_signals(const sigset_t *old) { pthread_sigmask(SIG_SETMASK, old, NULL); }

/* Remove temporary slot i (if any) and forget it. */
static void drop_temp(int i)
{
    sigset_t old;
    block_signals(&old);
    if (temp_live[i]) {
        temp_live[i] = 0;
        unlink(temp_path[i]);
    }
    restore_signals(&old);
}

/* Forget slot i without removing the file (it was renamed into place). */
static void keep_temp(int i) { temp_live[i] = 0; }

/* The folder part of path ("." or "/" when it has none). */
static void folder_of(const char *path, char *dir, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(dir, size, ".");
    else if (slash == path) snprintf(dir, size, "/");
    else snprintf(dir, size, "%.*s", (int)(slash - path), path);
}

/* A fresh temporary file beside path (same folder, so rename() is atomic),
 * with the permissions a newly created file would get, in slot. */
static int make_temp_beside(const char *path, int slot, char *err, size_t err_size)
{
    char name[sizeof temp_path[0]];
    const char *slash = strrchr(path, '/');
    int n = slash ? snprintf(name, sizeof name, "%.*s/.%s.XXXXXX", (int)(slash - path), path, slash + 1)
                  : snprintf(name, sizeof name, ".%s.XXXXXX", path);
    if (n < 0 || (size_t)n >= sizeof name) {
        snprintf(err, err_size, "output path '%s' is too long", path);
        return -1;
    }
    sigset_t old;
    block_signals(&old);
    int fd = mkstemp(name);
    if (fd >= 0) {
        memcpy(temp_path[slot], name, sizeof name);
        temp_live[slot] = 1;
    }
    restore_signals(&old);
    if (fd < 0) {
        snprintf(err, err_size, "cannot create a temporary file beside '%s': %s", path,
                 strerror(errno));
        return -1;
    }
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0) { /* mkstemp makes 0600 */
        snprintf(err, err_size, "cannot set the mode of '%s': %s", name, strerror(errno));
        close(fd);
        drop_temp(slot);
        return -1;
    }
    close(fd);
    return 0;
}

/*==== What a path is ======================================================*/

/* Where a path is, or would be: the file's device and inode when it exists,
 * else its folder's and its last component. */
typedef struct path_id {
    int exists;
    dev_t dev;
    ino_t ino;
    mode_t mode;
    char base[1024];
} path_id;

static int path_identity(const char *path, path_id *id)
{
    struct stat st;
    memset(id, 0, sizeof *id);
    if (stat(path, &st) == 0) {
        id->exists = 1;
        id->dev = st.st_dev;
        id->ino = st.st_ino;
        id->mode = st.st_mode;
        return 0;
    }
    char dir[4096];
    folder_of(path, dir, sizeof dir);
    const char *slash = strrchr(path, '/');
    snprintf(id->base, sizeof id->base, "%s", slash ? slash + 1 : path);
    if (stat(dir, &st) != 0) return -1;
    id->dev = st.st_dev;
    id->ino = st.st_ino;
    return 0;
}

static int same_path(const path_id *a, const path_id *b)
{
    return a->exists == b->exists && a->dev == b->dev && a->ino == b->ino &&
           (a->exists || strcmp(a->base, b->base) == 0);
}

static const char *file_kind(mode_t mode)
{
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

int output_check(const output_set *o, char *err, size_t err_size)
{
    const char *out_name[2] = {"-o", "--png"};
    const char *out_path[2] = {o->exr_path, o->png_path};
    path_id out[2], in;
    int known[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
        if (!out_path[i]) continue;
        if (path_identity(out_path[i], &out[i])) continue; /* output_check_writable() says why */
        known[i] = 1;
        if (out[i].exists && !S_ISREG(out[i].mode)) {
            snprintf(err, err_size, "%s '%s' exists and is %s: refusing to replace it",
                     out_name[i], out_path[i], file_kind(out[i].mode));
            return -1;
        }
        for (int k = 0; k < OUTPUT_MAX_INPUTS; ++k) {
            if (!o->input_path[k]) continue;
            if (path_identity(o->input_path[k], &in) == 0 && in.exists && same_path(&in, &out[i])) {
                snprintf(err, err_size, "%s '%s' is %s '%s': refusing to overwrite it",
                         out_name[i], out_path[i], o->input_what[k] ? o->input_what[k] : "an input",
                         o->input_path[k]);
                return -1;
            }
        }
    }
    if (known[0] && known[1] && same_path(&out[0], &out[1])) {
        snprintf(err, err_size, "--png '%s' and -o '%s' name the same file", o->png_path,
                 o->exr_path);
        return -1;
    }
    return 0;
}

int output_check_writable(const output_set *o, char *err, size_t err_size)
{
    const char *paths[2] = {o->exr_path, o->png_path};
    for (int i = 0; i < 2; ++i) {
        if (!paths[i]) continue;
        char dir[4096];
        folder_of(paths[i], dir, sizeof dir);
        if (access(dir, W_OK) != 0) {
            snprintf(err, err_size, "cannot write '%s': folder '%s': %s", paths[i], dir,
                     strerror(errno));
            return -1;
        }
    }
    return 0;
}

/*==== Writing =============================================================*/

int output_write(const output_set *o, const image_rgba *img, const unsigned char *rgb8,
                 const int32_t *cancel, char *err, size_t err_size)
{
    if (o->png_path && !rgb8) {
        snprintf(err, err_size, "no preview pixels for '%s'", o->png_path);
        return -1;
    }
    if (make_temp_beside(o->exr_path, TEMP_EXR, err, err_size)) return -1;
    if (image_write_exr(temp_path[TEMP_EXR], img, err, err_size)) goto fail;
    if (o->png_path) {
        if (make_temp_beside(o->png_path, TEMP_PNG, err, err_size)) goto fail;
        if (image_write_png(temp_path[TEMP_PNG], rgb8, img->width, img->height, err, err_size))
            goto fail;
    }
    /* The destinations may have changed while rendering. */
    if (output_check(o, err, err_size)) goto fail;
    if (cancel && __atomic_load_n(cancel, __ATOMIC_RELAXED)) {
        drop_temp(TEMP_EXR);
        drop_temp(TEMP_PNG);
        return 1;
    }
    if (rename(temp_path[TEMP_EXR], o->exr_path) != 0) {
        snprintf(err, err_size, "cannot rename '%s' to '%s': %s", temp_path[TEMP_EXR],
                 o->exr_path, strerror(errno));
        goto fail;
    }
    keep_temp(TEMP_EXR);
    if (o->png_path) {
        if (rename(temp_path[TEMP_PNG], o->png_path) != 0) {
            snprintf(err, err_size, "cannot rename '%s' to '%s': %s", temp_path[TEMP_PNG],
                     o->png_path, strerror(errno));
            unlink(o->exr_path); /* all or nothing */
            goto fail;
        }
        keep_temp(TEMP_PNG);
    }
    return 0;
fail:
    drop_temp(TEMP_EXR);
    drop_temp(TEMP_PNG);
    return -1;
}
