# LCM types and the inter-robot bridge.
