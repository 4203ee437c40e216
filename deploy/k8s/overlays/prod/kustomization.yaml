# Production: the released image from your registry, four workers of four CPUs to start with and
# 2 to 32 as their CPU use asks, a larger coordinator and volume.
#   kubectl apply -k deploy/k8s/overlays/prod
# Set newName to your registry's image. The autoscaler owns the number of workers once it runs
# (each apply sets it back to 4 until the autoscaler's next look).
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
images:
  - name: hyperlayout
    newName: registry.example.com/hyperlayout
    newTag: "0.1.0"
replicas:
  - name: hyperlayout-worker
    count: 4
patches:
  - path: resources.yaml
  - path: autoscaling.yaml
