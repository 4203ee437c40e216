# The cluster without environment: an overlay (overlays/dev, overlays/prod) sets the image, the
# number of workers and the resources. The image is named `hyperlayout` here; overlays map that
# name to a registry and tag with `images:`.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs: {app.kubernetes.io/part-of: hyperlayout}
resources:
  - coordinator.yaml
  - worker.yaml
  - worker-hpa.yaml
