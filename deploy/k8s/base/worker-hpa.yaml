# More workers while their CPUs are busy, fewer when they idle. Scaling down is slow on purpose:
# a removed worker's running tasks are done again elsewhere.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: hyperlayout-worker
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: hyperlayout-worker}
  minReplicas: 2
  maxReplicas: 8
  metrics:
    - type: Resource
      resource: {name: cpu, target: {type: Utilization, averageUtilization: 70}}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
      policies: [{type: Pods, value: 1, periodSeconds: 60}]
