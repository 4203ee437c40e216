#!/usr/bin/python3
"""Checks of deploy/ (registered in tests/CMakeLists.txt, run by ctest).

  check_deploy.py manifests SOURCE_DIR
      The Kubernetes manifests' structure: every file a kustomization names exists; every pod
      runs as the image's user, non-root, with no privilege escalation, no capabilities and a
      read-only root filesystem; every long-running container has startup, readiness and
      liveness probes on its --health-listen port; workers take their slots from their CPU
      limit; overlays set the image. With kubectl present, each overlay is rendered with
      `kubectl kustomize` and checked the same way.

  check_deploy.py commands SOURCE_DIR HYPERLAYOUT
      Every hyperlayout command line of deploy/k8s (containers' and init containers' command and
      args, raw and rendered), deploy/compose.yaml (command) and deploy/systemd/*.service
      (ExecStart) goes through `HYPERLAYOUT_PARSE_ONLY=1 HYPERLAYOUT ARGS...`; one that does not
      parse fails the check, naming its file and the command.
"""

import os
import re
import shlex
import shutil
import subprocess
import sys

import yaml

FAILURES = []


def fail(where, message):
    FAILURES.append(f"{where}: {message}")


def load_all(path):
    with open(path, encoding="utf-8") as f:
        return [doc for doc in yaml.safe_load_all(f) if doc is not None]


def pod_specs(doc):
    """(kind/name, pod spec) of a workload document."""
    kind = doc.get("kind", "")
    name = doc.get("metadata", {}).get("name", "?")
    spec = doc.get("spec") or {}
    if kind in ("Deployment", "StatefulSet", "DaemonSet", "ReplicaSet"):
        yield f"{kind}/{name}", (spec.get("template") or {}).get("spec") or {}
    elif kind == "Job":
        yield f"{kind}/{name}", (spec.get("template") or {}).get("spec") or {}
    elif kind == "CronJob":
        job = (spec.get("jobTemplate") or {}).get("spec") or {}
        yield f"{kind}/{name}", (job.get("template") or {}).get("spec") or {}
    elif kind == "Pod":
        yield f"{kind}/{name}", spec


def containers(pod):
    for c in pod.get("initContainers") or []:
        yield "initContainer", c
    for c in pod.get("containers") or []:
        yield "container", c


def is_hyperlayout(program):
    return os.path.basename(program) == "hyperlayout"


def container_command(c):
    """The hyperlayout arguments a container runs, or None when it runs something else. The
    image's entrypoint is hyperlayout: `args` alone are its arguments."""
    command = c.get("command")
    args = [str(a) for a in c.get("args") or []]
    if command:
        command = [str(a) for a in command]
        if not is_hyperlayout(command[0]):
            return None
        return command[1:] + args
    return args if args else None


def flag_value(args, flag):
    for i, a in enumerate(args):
        if a == flag and i + 1 < len(args):
            return args[i + 1]
        if a.startswith(flag + "="):
            return a[len(flag) + 1:]
    return None


def image_uid(source):
    with open(os.path.join(source, "deploy/Dockerfile"), encoding="utf-8") as f:
        text = f.read()
    users = re.findall(r"^USER\s+(\S+)", text, re.M)
    if not users or not re.fullmatch(r"\d+(:\d+)?", users[-1]):
        fail("deploy/Dockerfile", "the last USER must be numeric (uid:gid)")
        return None
    uid = users[-1].split(":")[0]
    if not re.search(rf"useradd\b[^\n]*--uid {uid}\b", text.replace("\\\n", " ")):
        fail("deploy/Dockerfile", f"useradd does not create uid {uid}")
    return int(uid)


def check_workloads(where, docs, uid):
    """Security context and probes of every workload in `docs`."""
    for doc in docs:
        for workload, pod in pod_specs(doc):
            at = f"{where} {workload}"
            sc = pod.get("securityContext") or {}
            if sc.get("runAsNonRoot") is not True:
                fail(at, "securityContext.runAsNonRoot must be true")
            for key in ("runAsUser", "runAsGroup", "fsGroup"):
                if uid is not None and sc.get(key) != uid:
                    fail(at, f"securityContext.{key} must be {uid}, the image's user")
            if pod.get("automountServiceAccountToken") is not False:
                fail(at, "automountServiceAccountToken must be false")
            long_running = doc.get("kind") in ("Deployment", "StatefulSet", "DaemonSet")
            for role, c in containers(pod):
                name = f"{at} {role} {c.get('name')}"
                csc = c.get("securityContext") or {}
                if csc.get("allowPrivilegeEscalation") is not False:
                    fail(name, "allowPrivilegeEscalation must be false")
                if csc.get("readOnlyRootFilesystem") is not True:
                    fail(name, "readOnlyRootFilesystem must be true")
                if "ALL" not in ((csc.get("capabilities") or {}).get("drop") or []):
                    fail(name, "capabilities.drop must hold ALL")
                if role != "container" or not long_running:
                    continue
                args = container_command(c) or []
                health = flag_value(args, "--health-listen")
                if health is None:
                    fail(name, "no --health-listen: the kubelet cannot probe a TLS port")
                    continue
                port = int(health.rsplit(":", 1)[1])
                for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
                    p = c.get(probe) or {}
                    if (p.get("grpc") or {}).get("port") != port:
                        fail(name, f"{probe} must be a grpc probe on the health port {port}")
                if args and args[0] == "worker":
                    if flag_value(args, "--slots") is not None:
                        fail(name, "--slots is set: a worker's slots follow its CPU limit")
                    if not ((c.get("resources") or {}).get("limits") or {}).get("cpu"):
                        fail(name, "a worker needs a CPU limit (its slots)")


def check_kustomization(source, folder):
    path = os.path.join(folder, "kustomization.yaml")
    rel = os.path.relpath(path, source)
    k = load_all(path)[0]
    for r in k.get("resources") or []:
        target = os.path.normpath(os.path.join(folder, r))
        if os.path.isdir(target):
            if not os.path.isfile(os.path.join(target, "kustomization.yaml")):
                fail(rel, f"resource {r}: a folder without kustomization.yaml")
        elif not os.path.isfile(target):
            fail(rel, f"resource {r}: no such file")
    for p in k.get("patches") or []:
        if "path" in p and not os.path.isfile(os.path.join(folder, p["path"])):
            fail(rel, f"patch {p['path']}: no such file")
    return k


def check_manifests(source):
    uid = image_uid(source)
    k8s = os.path.join(source, "deploy/k8s")
    base = os.path.join(k8s, "base")
    kb = check_kustomization(source, base)
    base_docs = []
    for r in kb.get("resources") or []:
        base_docs += load_all(os.path.join(base, r))
    check_workloads("deploy/k8s/base", base_docs, uid)
    kinds = {d.get("kind") for d in base_docs}
    for kind in ("StatefulSet", "Deployment", "Service", "HorizontalPodAutoscaler"):
        if kind not in kinds:
            fail("deploy/k8s/base", f"no {kind}")
    for d in base_docs:
        if d.get("kind") == "HorizontalPodAutoscaler":
            target = d["spec"]["scaleTargetRef"]
            metrics = d["spec"].get("metrics") or []
            cpu = [m for m in metrics if (m.get("resource") or {}).get("name") == "cpu"]
            if target.get("kind") != "Deployment" or not cpu:
                fail("deploy/k8s/base HorizontalPodAutoscaler", "must scale a Deployment on CPU")
            elif cpu[0]["resource"]["target"].get("averageUtilization") != 70:
                fail("deploy/k8s/base HorizontalPodAutoscaler", "CPU target must be 70 %")

    overlays = os.path.join(k8s, "overlays")
    names = sorted(os.listdir(overlays))
    if not {"dev", "prod"} <= set(names):
        fail("deploy/k8s/overlays", "dev and prod are required")
    for overlay in names:
        folder = os.path.join(overlays, overlay)
        rel = os.path.relpath(folder, source)
        k = check_kustomization(source, folder)
        images = [i for i in k.get("images") or [] if i.get("name") == "hyperlayout"]
        if not images or images[0].get("newTag") in (None, "", "latest"):
            fail(rel, "must set the image's tag (images: name hyperlayout, newTag not latest)")
        for p in k.get("patches") or []:
            if "path" in p:
                for doc in load_all(os.path.join(folder, p["path"])):
                    if not isinstance(doc, dict) or "kind" not in doc:
                        fail(f"{rel}/{p['path']}", "a patch without kind")
        rendered = render(folder)
        if rendered is not None:
            check_workloads(f"{rel} (rendered)", rendered, uid)
            check_rendered(rel, overlay, rendered)
        else:
            check_overlay_files(rel, folder, overlay, k)
    for dirpath, _, files in os.walk(k8s):
        for f in files:
            if f.endswith(".yaml"):
                with open(os.path.join(dirpath, f), encoding="utf-8") as text:
                    if "hyperlayout:latest" in text.read():
                        fail(os.path.relpath(os.path.join(dirpath, f), source),
                             "names hyperlayout:latest")


def check_rendered(rel, overlay, docs):
    workers = [d for d in docs if d.get("kind") == "Deployment"
               and d["metadata"]["name"] == "hyperlayout-worker"]
    hpas = [d for d in docs if d.get("kind") == "HorizontalPodAutoscaler"]
    for d in docs:
        for workload, pod in pod_specs(d):
            for _, c in containers(pod):
                image = c.get("image", "")
                if ":" not in image or image.endswith(":latest"):
                    fail(f"{rel} {workload}", f"image '{image}' has no tag set by the overlay")
    if not workers:
        fail(rel, "no worker Deployment")
        return
    replicas = workers[0]["spec"].get("replicas")
    if overlay == "dev" and (replicas != 1 or hpas):
        fail(rel, "dev runs exactly 1 worker, without autoscaling")
    if overlay == "prod":
        if replicas is None or replicas < 4:
            fail(rel, "prod starts 4 workers or more")
        if not hpas or (hpas[0]["spec"].get("minReplicas"), hpas[0]["spec"].get("maxReplicas")) \
                != (2, 32):
            fail(rel, "prod autoscales workers between 2 and 32")


def check_overlay_files(rel, folder, overlay, k):
    """What check_rendered asks of the workers, read from the overlay's files (no kubectl)."""
    counts = [r.get("count") for r in k.get("replicas") or []
              if r.get("name") == "hyperlayout-worker"]
    hpa_patches = []
    for p in k.get("patches") or []:
        if "path" in p:
            hpa_patches += [d for d in load_all(os.path.join(folder, p["path"]))
                            if d.get("kind") == "HorizontalPodAutoscaler"]
    if overlay == "dev":
        deleted = any(d.get("$patch") == "delete" for d in hpa_patches)
        if counts != [1] or not deleted:
            fail(rel, "dev runs exactly 1 worker (replicas), its autoscaler deleted by a patch")
    if overlay == "prod":
        spec = hpa_patches[0].get("spec") or {} if hpa_patches else {}
        if not counts or counts[0] < 4:
            fail(rel, "prod starts 4 workers or more (replicas)")
        if (spec.get("minReplicas"), spec.get("maxReplicas")) != (2, 32):
            fail(rel, "prod autoscales workers between 2 and 32 (a patch of the autoscaler)")


def render(folder):
    """`kubectl kustomize FOLDER` as documents; None without kubectl."""
    kubectl = shutil.which("kubectl")
    if kubectl is None:
        return None
    run = subprocess.run([kubectl, "kustomize", folder], capture_output=True, text=True,
                         timeout=120, check=False)
    if run.returncode != 0:
        fail(folder, f"kubectl kustomize failed: {run.stderr.strip()}")
        return []
    return [d for d in yaml.safe_load_all(run.stdout) if d is not None]


# --- command lines ---------------------------------------------------------------------------


def k8s_commands(source):
    """(where, args) of every hyperlayout container in deploy/k8s, raw files and rendered."""
    k8s = os.path.join(source, "deploy/k8s")
    for dirpath, _, files in sorted(os.walk(k8s)):
        for f in sorted(files):
            if not f.endswith(".yaml") or f == "kustomization.yaml":
                continue
            path = os.path.join(dirpath, f)
            for doc in load_all(path):
                for workload, pod in pod_specs(doc):
                    for role, c in containers(pod):
                        args = container_command(c)
                        if args is not None:
                            yield f"{os.path.relpath(path, source)} {workload} {role} " \
                                  f"{c.get('name')}", args
    overlays = os.path.join(k8s, "overlays")
    for overlay in sorted(os.listdir(overlays)):
        for doc in render(os.path.join(overlays, overlay)) or []:
            for workload, pod in pod_specs(doc):
                for role, c in containers(pod):
                    args = container_command(c)
                    if args is not None:
                        yield f"deploy/k8s/overlays/{overlay} (kubectl kustomize) {workload} " \
                              f"{role} {c.get('name')}", args


def compose_commands(source):
    path = os.path.join(source, "deploy/compose.yaml")
    doc = load_all(path)[0]
    for name, service in (doc.get("services") or {}).items():
        command = service.get("command")
        if command is None:
            continue
        args = shlex.split(command) if isinstance(command, str) else [str(a) for a in command]
        yield f"deploy/compose.yaml service {name}", args


# systemd specifiers in unit files: %i and %I are the instance (a coordinator address here).
SYSTEMD_SPECIFIERS = {"%i": "coordinator.example:7070", "%I": "coordinator.example:7070",
                      "%%": "%"}


def systemd_commands(source):
    folder = os.path.join(source, "deploy/systemd")
    for f in sorted(os.listdir(folder)):
        if not f.endswith(".service"):
            continue
        path = os.path.join(folder, f)
        with open(path, encoding="utf-8") as text:
            lines = text.read().replace("\\\n", " ").splitlines()
        for line in lines:
            m = re.match(r"\s*ExecStart\s*=\s*(.*)", line)
            if not m:
                continue
            words = shlex.split(m.group(1))
            while words and words[0][:1] in "-@+!:":
                words[0] = words[0][1:]
            if not words or not is_hyperlayout(words[0]):
                continue
            args = [re.sub(r"%[a-zA-Z%]", lambda s: SYSTEMD_SPECIFIERS.get(s.group(0), "x"), w)
                    for w in words[1:]]
            yield f"deploy/systemd/{f} ExecStart", args


def check_commands(source, binary):
    env = dict(os.environ, HYPERLAYOUT_PARSE_ONLY="1")
    env.pop("HYPERLAYOUT_LOG_LEVEL", None)
    counts = {}
    for family, found in (("deploy/k8s", k8s_commands(source)),
                          ("deploy/compose.yaml", compose_commands(source)),
                          ("deploy/systemd", systemd_commands(source))):
        for where, args in found:
            counts[family] = counts.get(family, 0) + 1
            run = subprocess.run([binary] + args, env=env, capture_output=True, text=True,
                                 timeout=30, check=False)
            if run.returncode != 0:
                fail(where, f"does not parse (exit {run.returncode}): hyperlayout "
                            f"{shlex.join(args)}\n    {run.stderr.strip()}")
    # An extractor that finds nothing would pass: each family has a known least count.
    for family, least in (("deploy/k8s", 4), ("deploy/compose.yaml", 4), ("deploy/systemd", 2)):
        if counts.get(family, 0) < least:
            fail(family, f"found {counts.get(family, 0)} hyperlayout command lines, expected "
                         f"{least} or more")
    print("command lines parsed: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))


def main(argv):
    if len(argv) >= 3 and argv[1] == "manifests":
        check_manifests(argv[2])
        if shutil.which("kubectl") is None:
            print("kubectl not found: overlays checked as files, not rendered")
    elif len(argv) >= 4 and argv[1] == "commands":
        check_commands(argv[2], argv[3])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    for f in FAILURES:
        print("FAIL " + f)
    print(f"{argv[1]}: {len(FAILURES)} problems")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
