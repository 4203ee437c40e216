# A small cluster for trying things out: one worker of one CPU, small requests, no autoscaling,
# the image built locally (docker build -f deploy/Dockerfile -t hyperlayout:dev .) and loaded
# into the cluster (kind load docker-image hyperlayout:dev, or minikube image load).
#   kubectl apply -k deploy/k8s/overlays/dev
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
images:
  - name: hyperlayout
    newTag: dev
replicas:
  - name: hyperlayout-worker
    count: 1
patches:
  - path: resources.yaml
  - path: no-autoscaling.yaml
