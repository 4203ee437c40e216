apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: hyperlayout-worker
spec:
  minReplicas: 2
  maxReplicas: 32
